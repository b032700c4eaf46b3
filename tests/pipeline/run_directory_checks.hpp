// Checks that the files of a run directory open with their own tools: the
// HDF5 snapshots with h5dump and the HDF5 API, the XDMF index against the
// datasets it names, CSV files with a consistent column count.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline::testing {

// Problems of snapshots.xdmf: every DataItem must name an existing dataset of
// its HDF5 file with the stated dimensions. Empty when all is well.
std::vector<std::string> xdmf_problems(const std::filesystem::path& xdmf);

// The <Time Value="..."/> entries of an XDMF file, in order.
std::vector<double> xdmf_times(const std::filesystem::path& xdmf);

// A double dataset of an HDF5 file, flattened (empty when absent), and its dimensions.
std::vector<double> h5_doubles(const std::filesystem::path& file, const std::string& dataset, std::vector<unsigned long long>* dims = nullptr);

// `h5dump -H FILE` exit code (0: readable).
int h5dump_exit_code(const std::filesystem::path& file);

// A CSV file's rows (header first) when every row has the header's column count; REQUIREs it.
std::vector<std::vector<std::string>> read_consistent_csv(const std::filesystem::path& file);

}  // namespace talus::pipeline::testing
