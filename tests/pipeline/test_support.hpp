// Helpers for the pipeline tests: scratch directories, parsing a scene given
// as text while collecting its diagnostics, and running the built `talus`
// executable (TALUS_EXECUTABLE) to check output and exit codes.
#pragma once

#include "pipeline/config.hpp"
#include "support/file_text.hpp"
#include "support/json_file.hpp"
#include "support/scratch_directory.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline::testing {

using talus::test::ScratchDirectory;  // a fresh directory for one test, removed at its end

// The diagnostics of a scene that must fail to load; fails the test when it loads.
std::vector<ConfigDiagnostic> diagnostics_of(const std::string& text, const std::vector<std::string>& overrides = {},
                                             const std::filesystem::path& source = "scene.toml");

// Whether some diagnostic's text contains every one of `parts`.
bool has_diagnostic(const std::vector<ConfigDiagnostic>& diagnostics, const std::vector<std::string>& parts);

// All diagnostics as text, for failure messages.
std::string joined(const std::vector<ConfigDiagnostic>& diagnostics);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // standard output and standard error together
};

// Runs `talus ARGUMENTS` through the shell (arguments are passed as written).
CommandResult run_talus(const std::string& arguments);

using talus::test::text_of;  // a file's whole content, byte for byte

using talus::test::json_of;  // a JSON file, parsed (throws when it is missing or malformed)

using talus::test::csv_rows;  // a CSV file's rows of cells, header first

// A minimal valid scene: materials, contact stiffnesses, a floor and two balls.
std::string minimal_scene();

}  // namespace talus::pipeline::testing
