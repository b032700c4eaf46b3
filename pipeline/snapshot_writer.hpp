// Ball snapshots for ParaView: snapshots.h5 holds one group per output time
// (balls leave the run, so each snapshot has its own count) and
// snapshots.xdmf, an XDMF 3 temporal collection of Polyvertex grids, points
// ParaView at the datasets. Layout of snapshots.h5:
//   /time_s                    (M)     double, s: the time of every snapshot
//   /snapshot_NNNNNN           group, attribute time_s (s), ball_count
//     position (N x 3) double, m    velocity (N x 3) double, m/s
//     radius   (N)     double, m    id       (N)     int64
// A snapshot with no ball left is not written (an empty grid is not valid
// XDMF). Written as snapshots.h5.partial; finish() closes it, writes
// snapshots.xdmf.partial and stages both, to be renamed with the run's other
// outputs (StagedOutputs). HDF5 stays in the .cpp file.
#pragma once

#include "dem/particles.hpp"
#include "pipeline/staged_outputs.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline {

class SnapshotWriter {
 public:
  explicit SnapshotWriter(const std::filesystem::path& run_directory);
  ~SnapshotWriter();  // an unfinished file is closed and keeps its .partial name
  SnapshotWriter(const SnapshotWriter&) = delete;
  SnapshotWriter& operator=(const SnapshotWriter&) = delete;

  // Resuming from a checkpoint: reopens snapshots.h5.partial, keeps the first
  // `times.size()` snapshots (those before the checkpoint) and drops later ones.
  SnapshotWriter(const std::filesystem::path& run_directory, const std::vector<double>& times, const std::vector<std::uint64_t>& counts);
  // For a checkpoint: flushes the file; the times and ball counts written so far.
  void flush(std::vector<double>& times, std::vector<std::uint64_t>& counts) const;

  void write(const dem::Particles& particles, double time);  // time in s
  void finish(StagedOutputs& staged);
  std::size_t snapshot_count() const { return snapshots_.size(); }

 private:
  struct Snapshot {
    std::string group;
    double time;
    std::size_t ball_count;
  };
  void close();
  std::string xdmf_text() const;

  std::filesystem::path directory_;
  std::int64_t file_ = -1;  // hid_t
  std::vector<Snapshot> snapshots_;
};

}  // namespace talus::pipeline
