// snapshots.h5 through the HDF5 C API (high-level H5LT calls) and its XDMF
// index (see snapshot_writer.hpp).
#include "pipeline/snapshot_writer.hpp"

#include "pipeline/errors.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <type_traits>

namespace talus::pipeline {

static_assert(std::is_same_v<hid_t, std::int64_t>, "SnapshotWriter stores the file id as std::int64_t");

namespace {

const char* file_name = "snapshots.h5";

void check(herr_t status, const std::string& what) {
  if (status < 0) throw InputError(fmt::format("writing {}: {} failed", file_name, what));
}

std::string data_item(const std::string& path, std::size_t count, int components, const char* number_type) {
  const std::string dimensions = components == 1 ? fmt::format("{}", count) : fmt::format("{} {}", count, components);
  return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"8\" Format=\"HDF\">{}:{}</DataItem>", dimensions,
                     number_type, file_name, path);
}

// File access with HDF5's metadata cache capped at 256 KiB. Its default
// adaptive cache grows with every snapshot group written (about 24 KB each
// for 2,500 balls) up to 32 MiB, so a long run's memory crept up by that
// much (19 MB over the demo at ten times its duration, 752 snapshots;
// tests/pipeline/long_run_tests.cpp); capped, it stays flat after the first
// hundred snapshots (measured +0.6 MB from 150 to 1500 snapshots). The cache
// changes when metadata is written, not the file's content.
class FileAccess {
 public:
  FileAccess() : list_(H5Pcreate(H5P_FILE_ACCESS)) {
    H5AC_cache_config_t config;
    config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    check(H5Pget_mdc_config(list_, &config), "reading the metadata cache configuration");
    config.set_initial_size = true;
    config.initial_size = 256 * 1024;  // bytes
    config.min_size = 128 * 1024;
    config.max_size = 256 * 1024;
    check(H5Pset_mdc_config(list_, &config), "capping the metadata cache");
  }
  ~FileAccess() { H5Pclose(list_); }
  FileAccess(const FileAccess&) = delete;
  FileAccess& operator=(const FileAccess&) = delete;
  hid_t id() const { return list_; }

 private:
  hid_t list_;
};

}  // namespace

SnapshotWriter::SnapshotWriter(const std::filesystem::path& run_directory) : directory_(run_directory) {
  const auto partial = partial_path_of(directory_ / file_name).string();
  const FileAccess access;
  file_ = H5Fcreate(partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.id());
  if (file_ < 0) throw InputError(fmt::format("cannot create {}", partial));
}

SnapshotWriter::SnapshotWriter(const std::filesystem::path& run_directory, const std::vector<double>& times,
                               const std::vector<std::uint64_t>& counts)
    : directory_(run_directory) {
  const auto partial = partial_path_of(directory_ / file_name).string();
  const FileAccess access;
  file_ = H5Fopen(partial.c_str(), H5F_ACC_RDWR, access.id());
  if (file_ < 0) throw InputError(fmt::format("cannot resume: cannot open {} (the checkpoint's snapshots)", partial));
  for (std::size_t k = 0; k < times.size(); ++k) snapshots_.push_back({fmt::format("/snapshot_{:06d}", k), times[k], counts.at(k)});
  for (std::size_t k = times.size();; ++k) {  // written after the checkpoint: the resumed run writes them again
    const std::string group = fmt::format("/snapshot_{:06d}", k);
    if (H5Lexists(file_, group.c_str(), H5P_DEFAULT) <= 0) break;
    check(H5Ldelete(file_, group.c_str(), H5P_DEFAULT), "removing " + group);
  }
}

void SnapshotWriter::flush(std::vector<double>& times, std::vector<std::uint64_t>& counts) const {
  if (file_ >= 0) check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  times.clear();
  counts.clear();
  for (const Snapshot& s : snapshots_) {
    times.push_back(s.time);
    counts.push_back(s.ball_count);
  }
}

SnapshotWriter::~SnapshotWriter() { close(); }

void SnapshotWriter::close() {
  if (file_ >= 0) H5Fclose(file_);
  file_ = -1;
}

void SnapshotWriter::write(const dem::Particles& particles, double time) {
  const std::size_t count = particles.size();
  if (count == 0 || file_ < 0) return;
  const std::string group = fmt::format("/snapshot_{:06d}", snapshots_.size());
  const hid_t group_id = H5Gcreate2(file_, group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (group_id < 0) throw InputError(fmt::format("writing {}: cannot create group {}", file_name, group));
  // In id order: the engine may keep the balls in another (spatial) order in memory.
  std::vector<double> positions(3 * count), velocities(3 * count), radii(count);
  std::vector<std::int64_t> ids(count);
  const std::vector<std::size_t> order = particles.indices_by_id();
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = order[k];
    for (int c = 0; c < 3; ++c) {
      positions[3 * k + static_cast<std::size_t>(c)] = particles.position[i][c];
      velocities[3 * k + static_cast<std::size_t>(c)] = particles.velocity[i][c];
    }
    radii[k] = particles.radius[i];
    ids[k] = particles.id[i];
  }
  const hsize_t vector_dims[2] = {count, 3}, scalar_dims[1] = {count};
  check(H5LTmake_dataset_double(group_id, "position", 2, vector_dims, positions.data()), group + "/position");
  check(H5LTmake_dataset_double(group_id, "velocity", 2, vector_dims, velocities.data()), group + "/velocity");
  check(H5LTmake_dataset_double(group_id, "radius", 1, scalar_dims, radii.data()), group + "/radius");
  check(H5LTmake_dataset(group_id, "id", 1, scalar_dims, H5T_NATIVE_INT64, ids.data()), group + "/id");
  H5Gclose(group_id);
  check(H5LTset_attribute_double(file_, group.c_str(), "time_s", &time, 1), group + " time_s");
  const auto ball_count = static_cast<long long>(count);
  check(H5LTset_attribute_long_long(file_, group.c_str(), "ball_count", &ball_count, 1), group + " ball_count");
  snapshots_.push_back({group, time, count});
}

std::string SnapshotWriter::xdmf_text() const {
  std::string text = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
                     "  <Grid Name=\"balls\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const Snapshot& s : snapshots_) {
    text += fmt::format("   <Grid Name=\"{}\" GridType=\"Uniform\">\n    <Time Value=\"{:.17g}\"/>\n", s.group.substr(1), s.time);
    text += fmt::format("    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n", s.ball_count);
    text += fmt::format("    <Geometry GeometryType=\"XYZ\">\n     {}\n    </Geometry>\n",
                        data_item(s.group + "/position", s.ball_count, 3, "Float"));
    text += fmt::format("    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n     {}\n    </Attribute>\n",
                        data_item(s.group + "/velocity", s.ball_count, 3, "Float"));
    text += fmt::format("    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n     {}\n    </Attribute>\n",
                        data_item(s.group + "/radius", s.ball_count, 1, "Float"));
    text += fmt::format("    <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n     {}\n    </Attribute>\n",
                        data_item(s.group + "/id", s.ball_count, 1, "Int"));
    text += "   </Grid>\n";
  }
  return text + "  </Grid>\n </Domain>\n</Xdmf>\n";
}

void SnapshotWriter::finish(StagedOutputs& staged) {
  if (file_ < 0) return;
  std::vector<double> times;
  for (const Snapshot& s : snapshots_) times.push_back(s.time);
  const hsize_t dims[1] = {times.size()};
  if (!times.empty()) check(H5LTmake_dataset_double(file_, "/time_s", 1, dims, times.data()), "/time_s");
  const hid_t file = file_;
  file_ = -1;
  check(H5Fclose(file), "closing the file");
  staged.add(directory_ / file_name);
  staged.write("snapshots.xdmf", xdmf_text());
}

}  // namespace talus::pipeline
