// Everything shipped under configs/ stays valid and documented: each *.toml
// passes `talus validate`, and configs/README.md equals the reference the
// schema generates (so the documentation cannot rot).
#include "test_support.hpp"

#include "pipeline/config_schema.hpp"
#include "pipeline/edit_distance.hpp"

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

using namespace talus::pipeline;
using talus::pipeline::testing::run_talus;
using talus::pipeline::testing::text_of;

namespace {

const std::filesystem::path configs_directory = std::filesystem::path(TALUS_SOURCE_DIR) / "configs";

std::vector<std::filesystem::path> shipped_configs() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(configs_directory)) {
    if (entry.is_regular_file() && entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST_CASE("every config under configs/ validates", "[fast]") {
  const auto files = shipped_configs();
  REQUIRE(files.size() >= 3);
  for (const auto& file : files) {
    const auto result = run_talus("validate '" + file.string() + "'");
    INFO(file.string() << ":\n" << result.output);
    CHECK(result.exit_code == 0);
    CHECK(result.output.starts_with("OK: "));
  }
}

TEST_CASE("configs/README.md is the generated schema reference", "[fast]") {
  const std::string committed = text_of(configs_directory / "README.md");
  INFO("configs/README.md is out of date; regenerate it with: build/talus validate --print-schema-markdown > "
       "configs/README.md");
  CHECK(committed == config_reference_markdown());
  CHECK(run_talus("validate --print-schema-markdown").output == config_reference_markdown());
}

TEST_CASE("the schema documents every key with a valid default", "[fast]") {
  const auto& schema = schema::scene_schema();
  for (const auto& table : schema.tables) {
    INFO(table.path);
    CHECK_FALSE(table.doc.empty());
    for (const auto& key : table.keys) {
      INFO(key.name);
      CHECK_FALSE(key.doc.empty());
      CHECK_FALSE((key.required && key.has_default()));
      CHECK((key.type == schema::ValueType::Choice) == !key.choices.empty());
      if (const auto* text = std::get_if<std::string>(&key.default_value); text && key.type == schema::ValueType::Choice) {
        CHECK(std::find(key.choices.begin(), key.choices.end(), *text) != key.choices.end());
      }
      if (key.applies_when) REQUIRE(table.key(key.applies_when->key) != nullptr);
    }
  }
  const std::string markdown = config_reference_markdown();
  CHECK(markdown.find("| `friction` | float | `0.5` |  | >= 0 |") != std::string::npos);
  CHECK(markdown.find("## `[[ball]]`") != std::string::npos);
}

TEST_CASE("edit distance counts swaps as one edit", "[fast]") {
  CHECK(edit_distance("friction", "friction") == 0);
  CHECK(edit_distance("fricton", "friction") == 1);
  CHECK(edit_distance("raduis", "radius") == 1);
  CHECK(edit_distance("", "abc") == 3);
  CHECK(nearest_name("fricton", {"normal_stiffness", "friction"}) == "friction");
  CHECK_FALSE(nearest_name("colour", {"name", "description"}).has_value());
}
