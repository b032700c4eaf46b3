// The plan of the accuracy–cost study (`talus bench accuracy`, issue 8): the
// scene under study and the table of knobs, read from a TOML file
// (bench/accuracy_study.toml is the study of the demo). Each knob is a list
// of settings, each a set of `--set` overrides of the scene; the study moves
// one knob at a time, the others at the scene's values. A knob is one entry
// of the table, in one of three forms:
//   key = "time.safety_factor", values = [...]      the key set to each value;
//   multiplies = ["KEY", ...], values = [...]        each key's scene value times each factor;
//   [[knob.setting]] label = "...", overrides = {...} explicit settings.
// With `key`, `scale_with_radius` lists keys multiplied by the ball-radius
// factor (N0 / N)^(1/3) (N the value, N0 the scene's; for release.ball_count:
// the same release volume as N balls) and `scale_inverse_with_radius` keys
// divided by it. A knob's own `overrides = { KEY = VALUE, ... }` are added to
// each of its settings (a key its settings set too is refused); whether a
// setting is the scene's own is still judged on the knob's key or label, so a
// knob can move one key with another one held off the scene's value (the
// packing's time step, with a step cap that lets every heap settle). A knob whose keys the schema does not have (`requires`, and
// every key it sets) is skipped and says so: sleeping balls enter the table
// once the engine has [sleep]. `reference` names the setting the others are
// compared with (the finest; default: the first).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace talus::pipeline {

struct StudySetting {
  std::string label;                   // as written in tables and plots, e.g. "0.05"
  std::vector<std::string> overrides;  // KEY=VALUE, VALUE as TOML
  bool is_scene_default = false;       // the scene's own value (every override equals it)
};

struct StudyKnob {
  std::string name;         // file-name safe, e.g. "safety_factor"
  std::string description;  // one line for tables and captions
  std::vector<StudySetting> settings;
  std::size_t reference = 0;  // index into settings
  std::string unavailable;    // non-empty: why the knob is skipped (a key missing from the schema)
};

struct StudyPlan {
  std::filesystem::path file;                 // the plan file
  std::filesystem::path scene;                // absolute
  std::optional<std::string> scenario;        // the scene's [[scenario]] to study
  std::vector<std::string> overrides;         // applied to every run, before the knob's
  std::vector<StudyKnob> knobs;
};

// Reads and checks the plan (InputError naming the file and knob: unknown
// keys, a setting whose overrides do not validate with the scene, a missing
// reference). `only_knobs` non-empty keeps those knobs (an unknown name is an
// error listing the plan's knobs).
StudyPlan read_study_plan(const std::filesystem::path& file, const std::vector<std::string>& only_knobs = {});

// Whether the scene schema has the dotted key (e.g. "sleep.enabled").
bool schema_has_key(const std::string& dotted_key);

}  // namespace talus::pipeline
