// HDF5 reading and writing of checkpoints (see checkpoint_file.hpp). Uses the
// HDF5 C API directly: a handful of calls, each checked, each handle closed
// by a small guard. Written for HDF5 1.10 (Debian bookworm): H5Ovisit2.
#include "pipeline/checkpoint_file.hpp"

#include "pipeline/atomic_file.hpp"
#include "pipeline/errors.hpp"

#include <hdf5.h>

#include <sstream>
#include <vector>

namespace talus::pipeline {

namespace {

// Closes an HDF5 handle with the right function when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(bool ok, const std::filesystem::path& path, const std::string& what) {
  if (!ok) throw InputError("checkpoint " + path.string() + ": " + what);
}

void write_text_attribute(hid_t object, const char* name, const std::string& text, const std::filesystem::path& path) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), text.empty() ? 1 : text.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const std::string value = text.empty() ? std::string(1, '\0') : text;
  check(attribute.valid() && H5Awrite(attribute.get(), type.get(), value.data()) >= 0, path, std::string("cannot write attribute ") + name);
}

std::string read_text_attribute(hid_t object, const char* name, const std::filesystem::path& path) {
  check(H5Aexists(object, name) > 0, path, std::string("no attribute '") + name + "': not a Talus checkpoint");
  Handle attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(attribute.get()), H5Tclose);
  std::string text(H5Tget_size(type.get()), '\0');
  check(H5Aread(attribute.get(), type.get(), text.data()) >= 0, path, std::string("cannot read attribute ") + name);
  while (!text.empty() && text.back() == '\0') text.pop_back();
  return text;
}

std::string format_lengths(const std::map<std::string, std::uint64_t>& lengths) {
  std::ostringstream text;
  for (const auto& [name, length] : lengths) text << name << '\t' << length << '\n';
  return text.str();
}

std::map<std::string, std::uint64_t> parse_lengths(const std::string& text) {
  std::map<std::string, std::uint64_t> lengths;
  std::istringstream lines(text);
  std::string name;
  std::uint64_t length = 0;
  while (std::getline(lines, name, '\t') && lines >> length) {
    lengths[name] = length;
    lines.ignore(1);
  }
  return lengths;
}

void write_entry(hid_t file, hid_t link_properties, const std::string& name, const dem::StateArchive::Bytes& bytes,
                 const std::filesystem::path& path) {
  const hsize_t size = bytes.size();
  Handle space(H5Screate_simple(1, &size, nullptr), H5Sclose);
  const std::string dataset_path = "/state/" + name;
  Handle dataset(H5Dcreate2(file, dataset_path.c_str(), H5T_NATIVE_UINT8, space.get(), link_properties, H5P_DEFAULT, H5P_DEFAULT),
                 H5Dclose);
  check(dataset.valid(), path, "cannot create dataset " + dataset_path);
  if (size > 0)
    check(H5Dwrite(dataset.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) >= 0, path,
          "cannot write dataset " + dataset_path);
}

// Every dataset under /state, read into the archive (visited recursively).
herr_t read_entry(hid_t group, const char* name, const H5O_info_t* info, void* data) {
  if (info->type != H5O_TYPE_DATASET) return 0;
  auto* archive = static_cast<dem::StateArchive*>(data);
  Handle dataset(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) return -1;
  Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const hssize_t size = H5Sget_simple_extent_npoints(space.get());
  if (size < 0) return -1;
  dem::StateArchive::Bytes bytes(static_cast<std::size_t>(size));
  if (size > 0 && H5Dread(dataset.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0) return -1;
  archive->set_blob(name, std::move(bytes));
  return 0;
}

}  // namespace

void write_checkpoint(const std::filesystem::path& path, const dem::StateArchive& archive, const CheckpointMetadata& metadata) {
  const std::filesystem::path partial = partial_path_of(path);
  {
    Handle file(H5Fcreate(partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    check(file.valid(), partial, "cannot create the file (is the run directory writable?)");
    Handle root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose);
    write_text_attribute(root.get(), "talus_checkpoint_config_hash", metadata.config_hash, partial);
    write_text_attribute(root.get(), "talus_version", metadata.talus_version, partial);
    write_text_attribute(root.get(), "talus_engine_fingerprint", metadata.engine_fingerprint, partial);
    write_text_attribute(root.get(), "threads", std::to_string(metadata.threads), partial);
    write_text_attribute(root.get(), "steps", std::to_string(metadata.steps), partial);
    write_text_attribute(root.get(), "simulated_time_s", std::to_string(metadata.time), partial);
    write_text_attribute(root.get(), "output_lengths", format_lengths(metadata.output_lengths), partial);
    write_text_attribute(root.get(), "config_path", metadata.config_path, partial);
    std::string overrides;
    for (const auto& line : metadata.overrides) overrides += line + '\n';
    write_text_attribute(root.get(), "overrides", overrides, partial);
    write_text_attribute(root.get(), "scenario", metadata.scenario, partial);
    Handle links(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
    H5Pset_create_intermediate_group(links.get(), 1);
    Handle state(H5Gcreate2(file.get(), "/state", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    check(state.valid(), partial, "cannot create group /state");
    for (const auto& [name, bytes] : archive.blobs()) write_entry(file.get(), links.get(), name, bytes, partial);
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL) >= 0, partial, "cannot flush (disk full?)");
  }
  std::error_code error;
  std::filesystem::rename(partial, path, error);
  check(!error, path, "cannot rename " + partial.string() + ": " + error.message());
}

dem::StateArchive read_checkpoint(const std::filesystem::path& path, CheckpointMetadata& metadata) {
  if (!std::filesystem::exists(path)) throw InputError("checkpoint " + path.string() + " does not exist");
  H5E_auto2_t old_handler = nullptr;
  void* old_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &old_handler, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our messages, not HDF5's stack dumps
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  H5Eset_auto2(H5E_DEFAULT, old_handler, old_data);
  check(file.valid(), path, "not an HDF5 file (truncated or corrupt?)");
  Handle root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose);
  metadata.config_hash = read_text_attribute(root.get(), "talus_checkpoint_config_hash", path);
  metadata.talus_version = read_text_attribute(root.get(), "talus_version", path);
  // Absent from the checkpoints written before the fingerprint was recorded: empty, refused on resume.
  metadata.engine_fingerprint = H5Aexists(root.get(), "talus_engine_fingerprint") > 0
                                    ? read_text_attribute(root.get(), "talus_engine_fingerprint", path)
                                    : std::string();
  metadata.threads = std::stoi(read_text_attribute(root.get(), "threads", path));
  metadata.steps = std::stoull(read_text_attribute(root.get(), "steps", path));
  metadata.time = std::stod(read_text_attribute(root.get(), "simulated_time_s", path));
  metadata.output_lengths = parse_lengths(read_text_attribute(root.get(), "output_lengths", path));
  metadata.config_path = read_text_attribute(root.get(), "config_path", path);
  std::istringstream overrides(read_text_attribute(root.get(), "overrides", path));
  metadata.overrides.clear();
  for (std::string line; std::getline(overrides, line);)
    if (!line.empty()) metadata.overrides.push_back(line);
  metadata.scenario = read_text_attribute(root.get(), "scenario", path);
  dem::StateArchive archive;
  check(H5Lexists(file.get(), "/state", H5P_DEFAULT) > 0, path, "no /state group: not a Talus checkpoint");
  Handle state(H5Gopen2(file.get(), "/state", H5P_DEFAULT), H5Gclose);
  check(H5Ovisit2(state.get(), H5_INDEX_NAME, H5_ITER_INC, read_entry, &archive, H5O_INFO_BASIC) >= 0, path,
        "cannot read the state datasets");
  return archive;
}

}  // namespace talus::pipeline
