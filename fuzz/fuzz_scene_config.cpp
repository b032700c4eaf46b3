// libFuzzer harness: the TOML scene reader and validator on arbitrary text.
// A bad scene must come back as ConfigError or InputError (exit code 2 in the
// CLI); any other exception, a crash or a sanitizer report is a finding.
#include "pipeline/config.hpp"
#include "pipeline/errors.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const talus::pipeline::SceneConfig config = talus::pipeline::parse_scene_config(text, "/nonexistent/fuzz/scene.toml");
    (void)talus::pipeline::summarize(config);
  } catch (const talus::InputError&) {
    // ConfigError derives from InputError: the expected outcome for bad text.
  }
  return 0;
}
