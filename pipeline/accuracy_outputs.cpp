// The accuracy study's outputs (see accuracy_study.hpp): accuracy_study.json
// (every figure; NaN as null), a CSV and a markdown table per knob, and one
// figure per knob drawn by gnuplot: left, the demo run's changes against the
// reference run (each relative to the reference's value) against the CPU
// time of the whole run (on a shared machine steadier than its wall time),
// with the Pareto front of the largest of them; right, the analytic
// cases' relative errors against each case's wall time. Written atomically.
#include "pipeline/accuracy_study.hpp"

#include "pipeline/atomic_file.hpp"
#include "pipeline/gnuplot.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace talus::pipeline {
namespace {

using Json = nlohmann::ordered_json;

Json number(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }

Json outcome_json(const RunOutcome& o) {
  return Json{{"wall_time_s", number(o.wall_seconds)},           {"steps", number(o.steps)},
              {"time_step_s", number(o.time_step_s)},           {"ball_count", number(o.ball_count)},
              {"total_mass_kg", number(o.total_mass_kg)},       {"stop_reason", o.stop_reason},
              {"engine_fingerprint", o.engine_fingerprint},
              {"first_entry_time_s", number(o.first_entry_time_s)}, {"runout_duration_95_s", number(o.runout_duration_s)},
              {"travel_angle_mass_centre_deg", number(o.travel_angle_deg)}, {"entered_mass_kg", number(o.entered_mass_kg)}};
}

Json differences_json(const RunDifferences& d) {
  return Json{{"entered_mass_l1", number(d.entered_mass_l1)},
              {"entered_mass_end", number(d.entered_mass_end)},
              {"first_entry_time_s", number(d.first_entry_time_s)},
              {"runout_duration_95_s", number(d.runout_duration_s)},
              {"travel_angle_deg", number(d.travel_angle_deg)},
              {"first_entry_time_relative", number(d.first_entry_time_relative)},
              {"runout_duration_relative", number(d.runout_duration_relative)},
              {"travel_angle_relative", number(d.travel_angle_relative)}};
}

Json setting_json(const SettingResult& s, bool reference) {
  Json analytic = Json::array();
  for (const auto& a : s.analytic)
    analytic.push_back(Json{{"name", a.name},
                            {"quantity", a.quantity},
                            {"measured", number(a.measured)},
                            {"exact", number(a.exact)},
                            {"relative_error", number(a.relative_error)},
                            {"wall_seconds", number(a.wall_seconds)},
                            {"steps", a.steps}});
  return Json{{"label", s.setting.label},         {"overrides", s.setting.overrides}, {"scene_default", s.setting.is_scene_default},
              {"reference", reference},           {"shared", s.shared},               {"reused", s.reused},  {"error", s.error},
              {"run_directory", s.run_directory}, {"total_seconds", number(s.total_seconds)}, {"cpu_seconds", number(s.cpu_seconds)},
              {"outcome", outcome_json(s.outcome)}, {"differences", differences_json(s.differences)}, {"analytic", analytic}};
}

std::string study_json(const StudyPlan& plan, const std::vector<KnobResult>& knobs, const StudyContext& c) {
  Json out{{"date_utc", c.date_utc},
           {"machine", c.machine},
           {"talus_version", c.talus_version},
           {"engine_fingerprint", c.engine_fingerprint},
           {"threads_per_run", c.threads},
           {"load_average_start", c.load_average_start},
           {"load_average_end", c.load_average_end},
           {"total_seconds", c.total_seconds},
           {"scene_stage_seconds", number(c.stage_seconds)},
           {"scene_stage_cpu_seconds", number(c.stage_cpu_seconds)},
           {"plan", Json{{"file", plan.file.string()}, {"scene", plan.scene.string()}, {"scenario", plan.scenario.value_or("")}, {"overrides", plan.overrides}}},
           {"knobs", Json::array()}};
  for (const auto& k : knobs) {
    Json settings = Json::array();
    for (std::size_t i = 0; i < k.settings.size(); ++i) settings.push_back(setting_json(k.settings[i], i == k.reference));
    out["knobs"].push_back(Json{{"name", k.knob.name},
                                {"description", k.knob.description},
                                {"reference", k.knob.settings[k.reference].label},
                                {"reference_note", k.reference_note},
                                {"unavailable", k.knob.unavailable},
                                {"figure", k.settings.empty() ? "" : "accuracy_" + k.knob.name + ".png"},
                                {"table", k.settings.empty() ? "" : "accuracy_" + k.knob.name + ".csv"},
                                {"settings", settings}});
  }
  return out.dump(2) + "\n";
}

std::string cell(double value, const char* format = "{:.3g}") { return std::isfinite(value) ? fmt::format(fmt::runtime(format), value) : ""; }

std::string csv_text(const KnobResult& k) {
  std::string text = "setting,scene_default,reference,run_wall_s,total_wall_s,total_cpu_s,steps,time_step_s,ball_count,stop_reason,first_entry_time_s,"
                     "runout_duration_95_s,travel_angle_deg,entered_mass_kg,entered_mass_l1,entered_mass_end_difference,"
                     "first_entry_time_difference_s,runout_duration_difference_s,travel_angle_difference_deg";
  if (!k.settings.empty())
    for (const auto& a : k.settings.front().analytic) text += fmt::format(",{0}_measured,{0}_exact,{0}_relative_error,{0}_wall_s", a.name);
  text += "\n";
  for (std::size_t i = 0; i < k.settings.size(); ++i) {
    const SettingResult& s = k.settings[i];
    const RunOutcome& o = s.outcome;
    const RunDifferences& d = s.differences;
    text += fmt::format("\"{}\",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", s.setting.label, s.setting.is_scene_default ? 1 : 0,
                        i == k.reference ? 1 : 0, cell(o.wall_seconds, "{:.4g}"), cell(s.total_seconds, "{:.4g}"), cell(s.cpu_seconds, "{:.4g}"),
                        cell(o.steps, "{:.0f}"),
                        cell(o.time_step_s, "{:.6g}"), cell(o.ball_count, "{:.0f}"), o.stop_reason, cell(o.first_entry_time_s, "{:.6g}"),
                        cell(o.runout_duration_s, "{:.6g}"), cell(o.travel_angle_deg, "{:.6g}"), cell(o.entered_mass_kg, "{:.6g}"),
                        cell(d.entered_mass_l1, "{:.6g}"), cell(d.entered_mass_end, "{:.6g}"), cell(d.first_entry_time_s, "{:.6g}"),
                        cell(d.runout_duration_s, "{:.6g}"), cell(d.travel_angle_deg, "{:.6g}"));
    for (const auto& a : s.analytic)
      text += fmt::format(",{},{},{},{}", cell(a.measured, "{:.8g}"), cell(a.exact, "{:.8g}"), cell(a.relative_error, "{:.6g}"),
                          cell(a.wall_seconds, "{:.4g}"));
    text += "\n";
  }
  return text;
}

std::string percent(double relative) { return std::isfinite(relative) ? fmt::format("{:.3g} %", 100.0 * relative) : "—"; }
std::string shown(double value, const char* format = "{:.3g}") { return std::isfinite(value) ? fmt::format(fmt::runtime(format), value) : "—"; }

std::string markdown_table(const KnobResult& k) {
  std::string text = "| setting | run-out wall, s | whole run wall, s | whole run CPU, s | steps | entered-mass L1 / total | Δ first entry, s | Δ run-out (95 %), s "
                     "| Δ travel angle, ° |";
  std::string rule = "|---|---|---|---|---|---|---|---|---|";
  for (const auto& a : k.settings.front().analytic) {
    text += fmt::format(" {} error |", a.name);
    rule += "---|";
  }
  text += "\n" + rule + "\n";
  for (std::size_t i = 0; i < k.settings.size(); ++i) {
    const SettingResult& s = k.settings[i];
    const std::string notes = fmt::format("{}{}{}", i == k.reference ? " (reference)" : "", s.setting.is_scene_default ? " (default)" : "",
                                          s.error.empty() ? "" : " (failed: " + s.error + ")");
    const std::string whole = fmt::format("{}{}", shown(s.total_seconds, "{:.1f}"), s.shared ? " (shared run)" : "");
    text += fmt::format("| {}{} | {} | {} | {} | {} | {} | {} | {} | {} |", s.setting.label, notes, shown(s.outcome.wall_seconds, "{:.1f}"), whole,
                        shown(s.cpu_seconds, "{:.1f}"),
                        shown(s.outcome.steps, "{:.0f}"), shown(s.differences.entered_mass_l1), shown(s.differences.first_entry_time_s),
                        shown(s.differences.runout_duration_s), shown(s.differences.travel_angle_deg));
    for (const auto& a : s.analytic) text += fmt::format(" {} |", percent(a.relative_error));
    text += "\n";
  }
  return text;
}

std::string study_markdown(const StudyPlan& plan, const std::vector<KnobResult>& knobs, const StudyContext& c) {
  std::string text = fmt::format(
      "# Accuracy–cost study\n\nScene {}{}, {} thread(s) per run; {}; talus {} (engine {}); {}; load average at the start {}, at the end {}; "
      "{:.0f} s in all. Wall and CPU times were measured in this one session, one run at a time; the figures plot the CPU time of "
      "the whole run (set-up included), steadier than wall time on a shared machine.{}\n\n"
      "Differences are against each knob's reference run (the finest setting). Analytic errors are relative to the exact values "
      "(restitution of a ball–wall and a head-on ball–ball impact in the full dashpot mode, a = 5/7 g sin θ on a 35° incline, "
      "the stopping distance under rolling resistance by sag), with the setting's time step factor, skin, stiffnesses, restitution, "
      "radius and sag.\n",
      plan.scene.filename().string(), plan.scenario ? " (scenario " + *plan.scenario + ")" : "", c.threads, c.machine, c.talus_version,
      c.engine_fingerprint.substr(0, 12), c.date_utc, c.load_average_start, c.load_average_end, c.total_seconds,
      std::isnan(c.stage_seconds)
          ? std::string()
          : fmt::format(" The scene's own stages (ingest, mesh, packing) were made once before the knobs, in {:.1f} s of CPU, and cached: "
                        "a run's set-up includes only the stages its setting changes, and a knob that re-packs the release (its "
                        "settings set [release] keys) gives each run a cache of its own, so each pays for its packing.",
                        c.stage_cpu_seconds));
  std::size_t reused = 0, runs = 0, other_engine = 0;
  for (const auto& k : knobs)
    for (const auto& s : k.settings) {
      runs += !s.shared;
      reused += s.reused && !s.shared;
      other_engine += s.reused && !s.shared && s.error.empty() && s.outcome.engine_fingerprint != c.engine_fingerprint;
    }
  if (reused > 0)
    text += fmt::format("\n{} of the {} runs were taken from an earlier study (--reuse-runs): their times are from then, and the "
                        "time and load averages above are this invocation's.\n", reused, runs);
  if (other_engine > 0)
    text += fmt::format("\n{} of the reused runs were made by another build of the engine (or one that did not record its "
                        "fingerprint; each run's is in accuracy_study.json): their outcomes may differ from this build's in the "
                        "last digits, and their times are that build's.\n", other_engine);
  for (const auto& k : knobs) {
    text += fmt::format("\n## {} (`{}`)\n\n", k.knob.description, k.knob.name);
    if (k.settings.empty()) {
      text += fmt::format("Not run: {}.\n", k.knob.unavailable);
      continue;
    }
    if (!k.reference_note.empty()) text += fmt::format("Note: {}.\n\n", k.reference_note);
    text += markdown_table(k) + fmt::format("\n![{0}](accuracy_{1}.png)\n\nFull table: `accuracy_{1}.csv`.\n", k.knob.description, k.knob.name);
  }
  return text;
}

// Demo errors below this are drawn at it (log axes).
constexpr double error_floor = 1e-6;
double plotted(double value) { return std::isfinite(value) ? std::max(value, error_floor) : std::nan(""); }

// The figure's data: the demo changes of every non-reference setting against its CPU time, the
// Pareto front of the largest change, and every setting's analytic errors against their wall time.
struct FigureData {
  std::string demo, front, analytic;
  int demo_points = 0, analytic_points = 0;
};

FigureData figure_data(const KnobResult& k) {
  FigureData data;
  std::vector<std::pair<double, double>> costs;  // (CPU time, largest change) of every non-reference setting
  for (std::size_t i = 0; i < k.settings.size(); ++i) {
    const SettingResult& s = k.settings[i];
    if (i != k.reference) {
      const RunDifferences& d = s.differences;
      const double values[] = {d.entered_mass_l1, d.first_entry_time_relative, d.runout_duration_relative, d.travel_angle_relative};
      double largest = std::nan("");
      for (const double v : values) {
        if (std::isfinite(v)) largest = std::isfinite(largest) ? std::max(largest, v) : v;
        data.demo_points += std::isfinite(v) && std::isfinite(s.cpu_seconds);
      }
      data.demo += fmt::format("{} {} {} {} {} \"{}\"\n", s.cpu_seconds, plotted(values[0]), plotted(values[1]), plotted(values[2]),
                               plotted(values[3]), s.setting.label);
      if (std::isfinite(largest) && std::isfinite(s.cpu_seconds)) costs.emplace_back(s.cpu_seconds, plotted(largest));
    }
    for (const auto& a : s.analytic) {
      data.analytic += fmt::format("{} {} ", a.wall_seconds, plotted(a.relative_error));
      data.analytic_points += std::isfinite(a.relative_error);
    }
    data.analytic += fmt::format("\"{}\"\n", s.setting.label);
  }
  std::sort(costs.begin(), costs.end());
  double best = INFINITY;
  for (const auto& [time, error] : costs)  // non-dominated: no cheaper setting has a smaller largest change
    if (error < best) {
      best = error;
      data.front += fmt::format("{} {}\n", time, error);
    }
  if (data.front.empty()) data.front = "NaN NaN\n";
  return data;
}

std::string demo_panel(const KnobResult& k, const FigureData& data, const std::string& demo_file, const std::string& front_file) {
  std::string script = "set xlabel 'CPU time of the whole demo run (set-up included), s'\nset ylabel 'change against the reference run "
                       "(relative)'\nset title " + gnuplot_quoted("demo run-out, reference " + k.settings[k.reference].setting.label) + "\n";
  if (const double reference_time = k.settings[k.reference].cpu_seconds; std::isfinite(reference_time) && reference_time > 0.0)
    script += fmt::format("set arrow 1 from {0}, graph 0 to {0}, graph 1 nohead dt 3 lc rgb 'gray40'\n"
                          "set label 2 'reference' at {0}, graph 0.95 right offset -0.5,0 textcolor rgb 'gray40'\n",
                          reference_time);
  if (data.demo_points == 0)
    return script + "set xrange [1:10]\nset yrange [1e-6:1]\nset label 1 'no differences to plot' at graph 0.3,0.5\nplot 1/0 notitle\n"
                    "unset label 1\nunset arrow 1\nunset label 2\n";
  return script + fmt::format("plot {0} using 1:2 with linespoints pt 7 title 'entered-mass curve, L1 / total mass', {0} using 1:3 with "
                              "linespoints pt 5 title 'first entry time', {0} using 1:4 with linespoints pt 9 title 'run-out duration (95 %)', "
                              "{0} using 1:5 with linespoints pt 11 title 'travel angle', {1} using 1:2 with lines dt 2 lw 2 lc rgb 'black' "
                              "title 'Pareto front (largest change)', {0} using 1:2:6 with labels offset 1,1 font ',8' notitle\n"
                              "unset arrow 1\nunset label 2\n",
                              demo_file, front_file);
}

std::string analytic_panel(const KnobResult& k, const FigureData& data, const std::string& analytic_file) {
  std::string script = "set xrange [*:*]\nset yrange [*:*]\nset xlabel 'analytic case wall time, s'\n"
                       "set ylabel 'relative error against the exact value'\nset title 'analytic cases'\n";
  const auto& cases = k.settings.front().analytic;
  if (data.analytic_points == 0 || cases.empty()) return script + "set xrange [1e-3:1]\nset yrange [1e-6:1]\nplot 1/0 notitle\n";
  std::string plots;
  for (std::size_t c = 0; c < cases.size(); ++c)
    plots += fmt::format("{}{} using {}:{} with linespoints pt {} title {}", c ? ", " : "", analytic_file, 2 * c + 1, 2 * c + 2, 5 + 2 * c,
                         gnuplot_quoted(cases[c].name));
  plots += fmt::format(", {} using 1:2:{} with labels offset 1,1 font ',8' notitle", analytic_file, 2 * cases.size() + 1);
  return script + "plot " + plots + "\n";
}

std::string figure_script(const KnobResult& k, const TemporaryDirectory& directory, const std::string& name) {
  const FigureData data = figure_data(k);
  const auto demo_file = gnuplot_quoted(directory.write(name + "-demo.dat", data.demo).string());
  const auto front_file = gnuplot_quoted(directory.write(name + "-front.dat", data.front).string());
  const auto analytic_file = gnuplot_quoted(directory.write(name + "-analytic.dat", data.analytic).string());
  std::string script = png_terminal(directory, name, 1300, 520);
  script += fmt::format("set multiplot layout 1,2 title {}\nset logscale xy\nset grid\nset format y '%.0e'\nset key bottom left box opaque\n",
                        gnuplot_quoted(k.knob.description));
  return script + demo_panel(k, data, demo_file, front_file) + analytic_panel(k, data, analytic_file) + "unset multiplot\n";
}

}  // namespace

void write_study_outputs(const std::filesystem::path& directory, const StudyPlan& plan, const std::vector<KnobResult>& knobs,
                         const StudyContext& context) {
  const TemporaryDirectory workspace("accuracy");
  for (const auto& k : knobs) {
    if (k.settings.empty()) continue;
    write_file_atomically(directory / ("accuracy_" + k.knob.name + ".csv"), csv_text(k));
    const std::string name = "accuracy_" + k.knob.name;
    write_file_atomically(directory / (name + ".png"), run_gnuplot(workspace, name, figure_script(k, workspace, name)));
  }
  write_file_atomically(directory / "accuracy_study.md", study_markdown(plan, knobs, context));
  write_file_atomically(directory / "accuracy_study.json", study_json(plan, knobs, context));
}

}  // namespace talus::pipeline
