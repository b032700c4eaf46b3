// Checkpoint files: an archive written to HDF5 and read back is the same
// byte for byte (entries nested, empty and large), metadata included; a
// missing, truncated or foreign file is an input error naming the file; a
// checkpoint is never visible under its final name while being written.
#include "pipeline/atomic_file.hpp"
#include "pipeline/checkpoint_file.hpp"
#include "pipeline/errors.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

using namespace talus::pipeline;
using talus::pipeline::testing::ScratchDirectory;
using talus::pipeline::testing::text_of;
using Catch::Matchers::ContainsSubstring;

namespace {

talus::dem::StateArchive sample_archive() {
  talus::dem::StateArchive archive;
  std::vector<double> large(100000);
  std::iota(large.begin(), large.end(), 0.5);
  archive.put("particles/position", large);
  archive.put("removed/id", std::vector<std::int64_t>{});
  archive.put_value("engine/steps", std::uint64_t{123456789012345});
  archive.put_text("engine/effects", "gravity rolling_resistance ");
  archive.put_value("effects/rolling_resistance/dissipated", -0.0);
  return archive;
}

}  // namespace

TEST_CASE("a checkpoint file reads back byte for byte", "[fast][checkpoint]") {
  ScratchDirectory scratch;
  const std::filesystem::path path = scratch.path() / "checkpoint.h5";
  CheckpointMetadata written;
  written.config_hash = "0123456789abcdef";
  written.talus_version = "0.1.0";
  written.engine_fingerprint = std::string(64, 'f');
  written.threads = 2;
  written.steps = 4000;
  written.time = 0.125;
  written.output_lengths = {{"energy.csv", 12345}, {"trajectories.csv", 0}};
  const auto archive = sample_archive();
  write_checkpoint(path, archive, written);
  CHECK(std::filesystem::exists(path));
  CHECK_FALSE(std::filesystem::exists((scratch.path() / "checkpoint.h5.partial").string()));

  CheckpointMetadata read;
  const auto restored = read_checkpoint(path, read);
  CHECK(restored.blobs() == archive.blobs());
  CHECK(read.config_hash == written.config_hash);
  CHECK(read.talus_version == written.talus_version);
  CHECK(read.engine_fingerprint == written.engine_fingerprint);
  CHECK(read.threads == 2);
  CHECK(read.steps == 4000);
  CHECK(read.time == 0.125);
  CHECK(read.output_lengths == written.output_lengths);
}

TEST_CASE("a checkpoint written before the engine fingerprint was recorded reads with none", "[fast][checkpoint]") {
  ScratchDirectory scratch;
  const std::filesystem::path path = scratch.path() / "checkpoint.h5";
  CheckpointMetadata written;
  written.engine_fingerprint = std::string(64, '0');
  write_checkpoint(path, sample_archive(), written);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(file >= 0);
  CHECK(H5Adelete(file, "talus_engine_fingerprint") >= 0);  // as the checkpoints of before
  H5Fclose(file);
  CheckpointMetadata read;
  read.engine_fingerprint = "stale";
  CHECK(read_checkpoint(path, read).blobs() == sample_archive().blobs());
  CHECK(read.engine_fingerprint.empty());  // resume_run refuses it: no build can show it wrote it
}

TEST_CASE("missing, truncated and foreign checkpoint files are input errors naming the file", "[fast][checkpoint]") {
  ScratchDirectory scratch;
  CheckpointMetadata metadata;
  const std::string missing = (scratch.path() / "nowhere.h5").string();
  CHECK_THROWS_AS(read_checkpoint(missing, metadata), talus::InputError);
  CHECK_THROWS_WITH(read_checkpoint(missing, metadata), ContainsSubstring(missing) && ContainsSubstring("does not exist"));

  const std::filesystem::path good = scratch.path() / "good.h5";
  write_checkpoint(good, sample_archive(), metadata);
  const std::string truncated = (scratch.path() / "truncated.h5").string();
  std::filesystem::copy_file(good, truncated);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(good) / 3);
  CHECK_THROWS_WITH(read_checkpoint(truncated, metadata), ContainsSubstring(truncated));

  const std::string foreign = (scratch.path() / "foreign.h5").string();
  const hid_t file = H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(file);
  CHECK_THROWS_WITH(read_checkpoint(foreign, metadata), ContainsSubstring(foreign) && ContainsSubstring("not a Talus checkpoint"));

  const std::string text = (scratch.path() / "text.h5").string();
  std::ofstream(text) << "not hdf5\n";
  CHECK_THROWS_WITH(read_checkpoint(text, metadata), ContainsSubstring("not an HDF5 file"));
}

TEST_CASE("a growing output file resumes at the checkpoint's length", "[fast][checkpoint]") {
  ScratchDirectory scratch;
  const auto path = scratch.path() / "energy.csv";
  std::uint64_t length = 0;
  {
    AtomicFile file(path);
    file.stream() << "time_s,total_J\n0,1\n";
    length = file.flushed_length();
    file.stream() << "0.1,0.9\n";  // written after the checkpoint: the resumed run writes it again
    file.flushed_length();
  }  // the run dies here: the file keeps its .partial name
  CHECK_FALSE(std::filesystem::exists(path));
  AtomicFile resumed(path, AtomicFile::ResumeAt{length});
  CHECK(resumed.flushed_length() == length);
  resumed.stream() << "0.1,0.9\n0.2,0.8\n";
  resumed.commit();
  const std::string text = text_of(path);
  CHECK(text == "time_s,total_J\n0,1\n0.1,0.9\n0.2,0.8\n");
  CHECK_THROWS_WITH(AtomicFile(scratch.path() / "absent.csv", AtomicFile::ResumeAt{3}), ContainsSubstring("absent.csv.partial") && ContainsSubstring("missing"));
}
