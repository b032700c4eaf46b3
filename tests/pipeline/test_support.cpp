// Implementation of the pipeline test helpers (see test_support.hpp).
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>

#include <array>
#include <atomic>
#include <cstdio>
#include <random>
#include <sys/wait.h>

namespace talus::pipeline::testing {

std::vector<ConfigDiagnostic> diagnostics_of(const std::string& text, const std::vector<std::string>& overrides,
                                             const std::filesystem::path& source) {
  try {
    parse_scene_config(text, source, overrides);
  } catch (const ConfigError& error) {
    return error.diagnostics();
  }
  FAIL("the scene loaded although errors were expected");
  return {};
}

bool has_diagnostic(const std::vector<ConfigDiagnostic>& diagnostics, const std::vector<std::string>& parts) {
  for (const auto& diagnostic : diagnostics) {
    const std::string text = diagnostic.text();
    bool all = true;
    for (const auto& part : parts) all = all && text.find(part) != std::string::npos;
    if (all) return true;
  }
  return false;
}

std::string joined(const std::vector<ConfigDiagnostic>& diagnostics) {
  std::string text;
  for (const auto& diagnostic : diagnostics) text += diagnostic.text() + "\n";
  return text;
}

CommandResult run_talus(const std::string& arguments) {
  const std::string command = std::string("'") + TALUS_EXECUTABLE + "' " + arguments + " 2>&1";
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer{};
  std::size_t count = 0;
  while ((count = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), count);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string minimal_scene() {
  return R"([scene]
name = "minimal"

[time]
duration = 1.0

[[material]]
name = "granite"
density = 2650.0

[[material]]
name = "limestone"
density = 2500.0

[contact.ball_ball]
normal_stiffness = 1.0e6
shear_stiffness = 5.0e5

[contact.ball_wall]
normal_stiffness = 2.0e6
shear_stiffness = 1.0e6
friction = 0.4

[effects.gravity]

[[wall]]
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 2]

[[ball]]
position = [0, 0, 1]
radius = 0.1

[[ball]]
position = [0.5, 0, 1]
radius = 0.2
material = "limestone"
)";
}

}  // namespace talus::pipeline::testing
