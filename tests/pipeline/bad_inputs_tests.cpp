// The bad-input catalogue end to end: every [[case]] of
// tests/bad_inputs/cases.toml is run through the built `talus` on a scratch
// copy of tests/bad_inputs, and must exit with its code (2: bad input), print
// a message holding each of its substrings (the file, key or value at fault),
// and leave nothing in its run directory that looks complete (the rule is in
// cases.toml's header). A new case in the manifest is picked up here without
// a change; the loop also checks that the catalogue keeps its 30-odd cases and
// that no case directory is left out of the manifest.
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <toml++/toml.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

using talus::pipeline::testing::run_talus;
using talus::pipeline::testing::ScratchDirectory;

namespace {

struct BadInputCase {
  std::string name, command, disk_full;
  int exit_code = 2;
  std::vector<std::string> message;
};

std::vector<BadInputCase> read_manifest(const std::filesystem::path& file) {
  const toml::table manifest = toml::parse_file(file.string());
  const toml::array* entries = manifest["case"].as_array();
  REQUIRE(entries != nullptr);
  std::vector<BadInputCase> cases;
  for (const auto& entry : *entries) {
    const toml::table& table = *entry.as_table();
    BadInputCase one;
    one.name = table["name"].value_or(std::string());
    one.command = table["command"].value_or(std::string());
    one.exit_code = table["exit_code"].value_or(2);
    one.disk_full = table["disk_full"].value_or(std::string());
    if (const toml::array* parts = table["message"].as_array())
      for (const auto& part : *parts) one.message.push_back(part.value_or(std::string()));
    cases.push_back(std::move(one));
  }
  return cases;
}

std::string replaced(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
    text.replace(at, key.size(), value);
  return text;
}

// The files of the run directory that a failed run must not leave; empty when none.
std::vector<std::string> complete_looking_files(const std::filesystem::path& run_directory) {
  std::vector<std::string> offending;
  if (!std::filesystem::exists(run_directory)) return offending;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(run_directory)) {
    if (entry.is_directory()) continue;
    const std::string name = entry.path().filename().string();
    const bool partial = name.size() > 8 && name.ends_with(".partial");
    if (!partial && name != "resolved_config.toml") offending.push_back(std::filesystem::relative(entry.path(), run_directory).string());
  }
  return offending;
}

}  // namespace

TEST_CASE("every bad input of the catalogue exits with 2, names what is wrong and leaves no complete-looking output",
          "[fast][bad_inputs]") {
  const std::filesystem::path source = std::filesystem::path(TALUS_SOURCE_DIR) / "tests" / "bad_inputs";
  const std::vector<BadInputCase> cases = read_manifest(source / "cases.toml");
  SECTION("the manifest: at least 30 cases of unique names, and every case directory among them") {
    CHECK(cases.size() >= 30);
    std::set<std::string> names;
    for (const auto& one : cases) CHECK(names.insert(one.name).second);
    for (const auto& entry : std::filesystem::directory_iterator(source)) {
      const std::string name = entry.path().filename().string();
      if (!entry.is_directory() || name == "common") continue;  // common/: the shared inputs
      INFO("directory tests/bad_inputs/" << name << " must be the name of a [[case]] in cases.toml");
      CHECK(names.count(name) == 1);
    }
  }

  ScratchDirectory scratch;
  const auto copy = scratch.path() / "cases";
  std::filesystem::copy(source, copy, std::filesystem::copy_options::recursive);
  for (const auto& one : cases) {
    DYNAMIC_SECTION(one.name) {
      const auto run_directory = scratch.path() / "runs" / one.name;
      if (!one.disk_full.empty()) {
        if (!std::filesystem::exists("/dev/full")) {
          WARN("no /dev/full: the full-disk case " << one.name << " is skipped");
          continue;
        }
        std::filesystem::create_directories(run_directory);
        std::filesystem::create_symlink("/dev/full", run_directory / one.disk_full);
      }
      std::string command = replaced(one.command, "{case}", (copy / one.name).string());
      command = replaced(command, "{cases}", copy.string());
      command = replaced(command, "{run}", run_directory.string());
      const auto result = run_talus(command);
      INFO("talus " << command << "\n" << result.output);
      CHECK(result.exit_code == one.exit_code);
      CHECK(!one.message.empty());
      for (const auto& part : one.message) CHECK_THAT(result.output, Catch::Matchers::ContainsSubstring(part));
      std::string offending;
      for (const auto& file : complete_looking_files(run_directory)) offending += " " + file;
      INFO("files of " << run_directory.string() << " that look complete :" << offending);
      CHECK(offending.empty());
    }
  }
}
