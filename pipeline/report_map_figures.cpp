// Map figures of the report (see report_figures.hpp): per run, the water
// entry points over a hillshade of the DTM at the first entry and at the end
// (paper Figs. 8 and 10: where the balls are when the first one reaches the
// water), and the deposit thickness. Hillshade and deposit grids are computed
// in report_grids.cpp; gnuplot draws the hillshade as an RGB image (wet cells
// tinted blue), balls as circles of their true radius, entry points coloured
// by the entering ball's mass, deposit cells as boxes coloured by thickness.
#include "pipeline/report_figures.hpp"

#include "pipeline/report_grids.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace talus::pipeline::report {
namespace {

constexpr int largest_image_side = 500;  // cells; larger DTMs are drawn from every n-th cell

std::string number_text(double value) { return fmt::format("{:.10g}", value); }

// The run's hillshade as "x y r g b" rows for gnuplot's rgbimage: cell
// centres of every stride-th cell, grey by shade, wet cells tinted blue,
// cells without a value white. Returns the plot clause, or "" without terrain.
std::string hillshade_layer(const RunData& run, PlotWorkspace& workspace, const std::string& name) {
  if (!run.terrain) return "";
  const dem::HeightGrid& dtm = run.terrain->dtm;
  const auto& wet = run.terrain->water_mask;
  const std::vector<double> shade = hillshade(dtm);
  const int stride = std::max(1, (std::max(dtm.width, dtm.height) + largest_image_side - 1) / largest_image_side);
  std::string text;
  for (int row = 0; row < dtm.height; row += stride) {
    for (int column = 0; column < dtm.width; column += stride) {
      const std::size_t cell = dtm.index(column, row);
      const double grey = std::isnan(shade[cell]) ? 255.0 : 60.0 + 195.0 * shade[cell];
      const bool water = !wet.empty() && wet[cell];
      const double red = water ? 0.45 * grey : grey, green = water ? 0.6 * grey + 30.0 : grey, blue = water ? 0.5 * grey + 110.0 : grey;
      text += fmt::format("{} {} {:.0f} {:.0f} {:.0f}\n", number_text(dtm.cell_centre_x(column)), number_text(dtm.cell_centre_y(row)),
                          red, green, std::min(blue, 255.0));
    }
    text += '\n';
  }
  const auto file = workspace.directory().write(name + "-hillshade.dat", text);
  return gnuplot_quoted(file.string()) + " using 1:2:3:4:5 with rgbimage notitle";
}

// Axis settings: the DTM's extent when there is one, else gnuplot's autoscale; equal scales.
std::string map_axes(const RunData& run) {
  std::string axes = "set size ratio -1\nset xlabel 'x, m'\nset ylabel 'y, m'\nset key below\n";
  if (!run.terrain) axes += "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
  if (run.terrain) {  // projected coordinates: whole metres, not 6.0001e+06
    const auto& dtm = run.terrain->dtm;
    axes += fmt::format("set format x '%.0f'\nset format y '%.0f'\nset xtics rotate by -30\nset xrange [{}:{}]\nset yrange [{}:{}]\n", number_text(dtm.origin_x), number_text(dtm.east_edge()),
                        number_text(dtm.south_edge()), number_text(dtm.origin_y));
  }
  return axes;
}

std::string points_file(PlotWorkspace& workspace, const std::string& name, const std::vector<std::array<double, 3>>& points) {
  std::string text;
  for (const auto& point : points) text += fmt::format("{} {} {}\n", number_text(point[0]), number_text(point[1]), number_text(point[2]));
  return gnuplot_quoted(workspace.directory().write(name + ".dat", text).string());
}

// Joins the non-empty plot clauses into one plot command.
std::string plot_command(const std::vector<std::string>& clauses) {
  std::vector<std::string> used;
  for (const auto& clause : clauses)
    if (!clause.empty()) used.push_back(clause);
  return "plot " + fmt::format("{}", fmt::join(used, ", \\\n  ")) + "\n";
}

std::string circles_clause(PlotWorkspace& workspace, const std::string& name, const std::vector<std::array<double, 3>>& balls,
                           const char* colour, const std::string& title) {
  if (balls.empty()) return "";
  return points_file(workspace, name, balls) + fmt::format(" using 1:2:3 with circles fs transparent solid 0.55 noborder lc rgb '{}' title {}",
                                                           colour, gnuplot_quoted(title));
}

std::string entries_clause(PlotWorkspace& workspace, const std::string& name, const std::vector<std::array<double, 3>>& entries,
                           const std::string& title) {
  if (entries.empty()) return "";
  return points_file(workspace, name, entries) + " using 1:2:3 with points pt 7 ps 1.3 lc palette title " + gnuplot_quoted(title);
}

// Final balls by state: on land (rest, moving) and in the water; removed balls are not drawn.
void final_ball_layers(const RunData& run, std::vector<std::array<double, 3>>& land, std::vector<std::array<double, 3>>& water) {
  if (!run.final_balls.has_rows()) return;
  const CsvTable& table = *run.final_balls.table;
  const auto &x = table.column("x_m"), &y = table.column("y_m"), &radius = table.column("radius_m");
  const auto& state = table.text("state");
  for (std::size_t ball = 0; ball < table.row_count; ++ball) {
    if (!std::isfinite(x[ball]) || !std::isfinite(y[ball])) continue;
    if (state[ball] == "rest" || state[ball] == "moving") land.push_back({x[ball], y[ball], radius[ball]});
    if (state[ball] == "water") water.push_back({x[ball], y[ball], radius[ball]});
  }
}

std::string entry_map_plot(const RunData& run, PlotWorkspace& workspace) {
  const std::string name = workspace.unique_name("entry-map");
  const CsvTable& events = *run.entry_events.table;
  const auto &time = events.column("time_s"), &x = events.column("x_m"), &y = events.column("y_m"), &mass = events.column("mass_kg");
  const double first = run.first_entry_time.value_or(0.0);
  std::vector<std::array<double, 3>> all_entries, first_entries;
  double total_mass = 0.0;
  for (std::size_t row = 0; row < events.row_count; ++row) {
    all_entries.push_back({x[row], y[row], mass[row]});
    if (time[row] <= first + 1e-9 * std::max(1.0, std::abs(first))) first_entries.push_back(all_entries.back());
    total_mass += std::isfinite(mass[row]) ? mass[row] : 0.0;
  }
  const auto [lightest, heaviest] = std::minmax_element(mass.begin(), mass.end());
  const double top = *heaviest > *lightest ? *heaviest : *lightest * 1.01 + 1.0;
  const std::string hill = hillshade_layer(run, workspace, name);
  std::string script = png_terminal(workspace.directory(), name, 1300, 620) + map_axes(run);
  script += fmt::format("set palette defined (0 '#fff176', 0.5 '#ff9800', 1 '#b71c1c')\nset cbrange [{}:{}]\n"
                        "set cblabel 'mass of the entering ball, kg'\nset multiplot layout 1,2\n",
                        number_text(*lightest), number_text(top));
  std::vector<std::array<double, 3>> balls_then;
  std::string then_title, missing_balls = " (no trajectories.csv: balls not drawn)";
  if (run.at_first_entry) {
    for (std::size_t ball = 0; ball < run.at_first_entry->x.size(); ++ball)
      balls_then.push_back({run.at_first_entry->x[ball], run.at_first_entry->y[ball], run.at_first_entry->radius[ball]});
    then_title = fmt::format("balls at t = {:.4g} s (trajectories.csv)", run.at_first_entry->time);
    missing_balls.clear();
  }
  script += fmt::format("set title {}\n", gnuplot_quoted(fmt::format("{}: at the first entry, t = {:.4g} s{}", run.legend, first, missing_balls)));
  script += plot_command({hill, circles_clause(workspace, name + "-then", balls_then, "#6d4c41", then_title),
                          entries_clause(workspace, name + "-first", first_entries, "first entry point")});
  std::vector<std::array<double, 3>> land, water;
  final_ball_layers(run, land, water);
  const auto end_time = run.summary.numbers.find("simulated_time_s");
  const std::string end_text = end_time == run.summary.numbers.end() ? "" : fmt::format(", t = {:.4g} s", end_time->second);
  script += fmt::format("set title {}\n", gnuplot_quoted(fmt::format("{}: at the end{}; {} entries, {:.4g} kg", run.legend, end_text,
                                                                      events.row_count, total_mass)));
  script += plot_command({hill, circles_clause(workspace, name + "-land", land, "#6d4c41", "balls on land at the end"),
                          circles_clause(workspace, name + "-water", water, "#1565c0", "balls in the water at the end"),
                          entries_clause(workspace, name + "-all", all_entries, "entry points")});
  return run_gnuplot(workspace.directory(), name, script + "unset multiplot\n");
}

std::string deposit_plot(const RunData& run, const std::vector<std::array<double, 3>>& land, PlotWorkspace& workspace) {
  const std::string name = workspace.unique_name("deposit");
  std::vector<double> x, y, radius;
  for (const auto& ball : land) {
    x.push_back(ball[0]);
    y.push_back(ball[1]);
    radius.push_back(ball[2]);
  }
  const double cell = deposit_cell_size(radius);
  const DepositGrid grid = deposit_thickness(x, y, radius, cell);
  std::string text;
  double thickest = 0.0;
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      const double thickness = grid.thickness[grid.index(column, row)];
      if (!(thickness > 0.0)) continue;
      thickest = std::max(thickest, thickness);
      text += fmt::format("{} {} {} {} {}\n", number_text(grid.cell_centre_x(column)), number_text(grid.cell_centre_y(row)),
                          number_text(0.5 * cell), number_text(0.5 * cell), number_text(thickness));
    }
  }
  const auto file = workspace.directory().write(name + ".dat", text);
  std::string script = png_terminal(workspace.directory(), name, 760, 620) + map_axes(run);
  script += fmt::format("set palette defined (0 '#fff7bc', 0.5 '#fe9929', 1 '#662506')\nset cbrange [0:{}]\n"
                        "set cblabel 'deposit thickness, m'\nset title {}\n",
                        number_text(thickest), gnuplot_quoted(fmt::format("{}: {} balls on land, cells of {:.3g} m", run.legend, land.size(), cell)));
  script += plot_command({hillshade_layer(run, workspace, name),
                          gnuplot_quoted(file.string()) + " using 1:2:3:4:5 with boxxyerror fs transparent solid 0.85 noborder lc palette notitle"});
  return run_gnuplot(workspace.directory(), name, script);
}

std::string terrain_remark(const RunData& run) { return run.terrain ? "" : "No hillshade: " + run.terrain_note + "."; }

}  // namespace

Figure entry_map_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace) {
  Figure figure{"fig-entry-map", "Water entry points at the first entry and at the end",
                "Per scenario, over a hillshade of the DTM (Horn's method, light from 315° at 45°; cells under water "
                "tinted blue): left, the balls (true radius, from trajectories.csv at the record nearest the first "
                "entry) and the first entry point; right, the balls at the end (final_balls.csv) and every entry point "
                "(water_entry_events.csv), coloured by the mass of the entering ball. The paper's Figs. 8 and 10.",
                ""};
  std::vector<std::string> reasons;
  std::string panels;
  for (std::size_t index = 0; index < runs.size(); ++index) {
    const RunData& run = runs[index];
    const std::string id = fmt::format("fig-entry-map-{}", index + 1);
    if (run.entry_events.has_rows()) {
      panels += panel_html(id, run, image_html(entry_map_plot(run, workspace), "water entry map of " + run.legend) +
                                        (run.terrain ? "" : note_html(terrain_remark(run))));
      continue;
    }
    reasons.push_back(run.entry_events.table ? "no ball entered the water" : run.entry_events.absent_reason);
    panels += panel_html(id, run, note_html(reasons.back()));
  }
  figure.body = reasons.size() == runs.size() ? absent_everywhere_note(runs, reasons) : panels_html(panels);
  return figure;
}

Figure deposit_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace) {
  Figure figure{"fig-deposit-thickness", "Deposit thickness",
                "Per scenario: the solid volume (4/3)πr³ of the balls on land at the end (final_balls.csv, state rest "
                "or moving), summed per grid cell and divided by the cell area, m; the cell edge is one diameter of the "
                "largest ball. Over the hillshade of the DTM where the scene has one.",
                ""};
  std::vector<std::string> reasons;
  std::string panels;
  for (std::size_t index = 0; index < runs.size(); ++index) {
    const RunData& run = runs[index];
    const std::string id = fmt::format("fig-deposit-thickness-{}", index + 1);
    std::vector<std::array<double, 3>> land, water;
    final_ball_layers(run, land, water);
    if (!land.empty()) {
      panels += panel_html(id, run, image_html(deposit_plot(run, land, workspace), "deposit thickness of " + run.legend) +
                                        (run.terrain ? "" : note_html(terrain_remark(run))));
      continue;
    }
    reasons.push_back(!run.final_balls.table ? run.final_balls.absent_reason : "no ball is on land at the end (all in the water or removed)");
    panels += panel_html(id, run, note_html(reasons.back()));
  }
  figure.body = reasons.size() == runs.size() ? absent_everywhere_note(runs, reasons) : panels_html(panels);
  return figure;
}

}  // namespace talus::pipeline::report
