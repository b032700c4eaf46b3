// Implementation of the run-directory checks (see run_directory_checks.hpp).
#include "run_directory_checks.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <hdf5.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>

namespace talus::pipeline::testing {
namespace {

// Dimensions of a dataset, or nothing when it does not exist.
std::vector<unsigned long long> dataset_dims(hid_t file, const std::string& path) {
  if (H5Lexists(file, path.substr(0, path.find('/', 1)).c_str(), H5P_DEFAULT) <= 0) return {};
  if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) return {};
  const hid_t dataset = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (dataset < 0) return {};
  const hid_t space = H5Dget_space(dataset);
  hsize_t dims[8] = {};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  H5Sclose(space);
  H5Dclose(dataset);
  return {dims, dims + std::max(rank, 0)};
}

}  // namespace

std::vector<std::string> xdmf_problems(const std::filesystem::path& xdmf) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::vector<std::string> problems;
  const std::string text = text_of(xdmf);
  if (text.find("<Xdmf Version=\"3.0\">") == std::string::npos) problems.push_back("no <Xdmf Version=\"3.0\"> root");
  if (text.find("CollectionType=\"Temporal\"") == std::string::npos) problems.push_back("no temporal collection");
  const std::regex item("<DataItem Dimensions=\"([0-9 ]+)\"[^>]*Format=\"HDF\">([^:<]+):([^<]+)</DataItem>");
  std::size_t items = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), item); it != std::sregex_iterator(); ++it, ++items) {
    const std::string dimensions = (*it)[1], file_name = (*it)[2], dataset = (*it)[3];
    const auto h5 = xdmf.parent_path() / file_name;
    const hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
      problems.push_back("cannot open " + h5.string());
      continue;
    }
    std::vector<unsigned long long> expected;
    std::istringstream numbers(dimensions);
    for (unsigned long long n; numbers >> n;) expected.push_back(n);
    const auto found = dataset_dims(file, dataset);
    if (found.empty()) problems.push_back("missing dataset " + dataset);
    else if (found != expected) problems.push_back("dimensions of " + dataset + " differ from '" + dimensions + "'");
    H5Fclose(file);
  }
  if (items == 0) problems.push_back("no DataItem");
  return problems;
}

std::vector<double> xdmf_times(const std::filesystem::path& xdmf) {
  const std::string text = text_of(xdmf);
  const std::regex time("<Time Value=\"([^\"]+)\"/>");
  std::vector<double> times;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), time); it != std::sregex_iterator(); ++it)
    times.push_back(std::stod((*it)[1]));
  return times;
}

std::vector<double> h5_doubles(const std::filesystem::path& path, const std::string& name, std::vector<unsigned long long>* dims) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return {};
  const auto found = dataset_dims(file, name);
  std::vector<double> values;
  if (!found.empty()) {
    std::size_t count = 1;
    for (const auto d : found) count *= d;
    values.resize(count);
    const hid_t dataset = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    if (H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) values.clear();
    H5Dclose(dataset);
  }
  H5Fclose(file);
  if (dims) *dims = found;
  return values;
}

int h5dump_exit_code(const std::filesystem::path& file) {
  const std::string command = "h5dump -H '" + file.string() + "' > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::vector<std::string>> read_consistent_csv(const std::filesystem::path& file) {
  REQUIRE(std::ifstream(file).good());
  const std::vector<std::vector<std::string>> rows = csv_rows(file);
  REQUIRE_FALSE(rows.empty());
  for (const auto& row : rows) {
    INFO(file.string());
    REQUIRE(row.size() == rows.front().size());
  }
  return rows;
}

}  // namespace talus::pipeline::testing
