// Time-series figures of the report (see report_figures.hpp): cumulative
// entered mass, entry rate and intact bonds of all runs in one plot each, and
// the energy budget of each run. Data go to whitespace-separated files in the
// temporary directory; the gnuplot scripts only plot them. Also the HTML
// pieces the map figures share.
#include "pipeline/report_figures.hpp"

#include "pipeline/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>

namespace talus::pipeline::report {
namespace {

// Which table of a run a time-series figure reads, and which column.
struct SeriesSpecification {
  std::string id, title, caption, file_stem, y_column, y_label;
  OptionalTable RunData::*table;
  std::string none_note;  // when every run has the file but no rows
};

std::string series_value_text(double value) { return std::isfinite(value) ? fmt::format("{:.10g}", value) : "NaN"; }

// Writes columns (equal lengths) to a data file in the workspace; returns its path.
std::filesystem::path write_columns(PlotWorkspace& workspace, const std::string& name, const std::vector<const std::vector<double>*>& columns) {
  std::string text;
  const std::size_t rows = columns.empty() ? 0 : columns.front()->size();
  for (std::size_t row = 0; row < rows; ++row) {
    for (std::size_t column = 0; column < columns.size(); ++column) {
      if (column > 0) text += ' ';
      text += series_value_text((*columns[column])[row]);
    }
    text += '\n';
  }
  return workspace.directory().write(name + ".dat", text);
}

const char* line_colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

std::string series_plot(const std::vector<const RunData*>& runs, const SeriesSpecification& specification, PlotWorkspace& workspace) {
  const std::string name = workspace.unique_name(specification.file_stem);
  std::string script = png_terminal(workspace.directory(), name, 900, 520);
  script += fmt::format("set xlabel 'time, s'\nset ylabel {}\nset grid\nset key top left box opaque\nset format y '%.4g'\nplot ",
                        gnuplot_quoted(specification.y_label));
  for (std::size_t index = 0; index < runs.size(); ++index) {
    const CsvTable& table = *((*runs[index]).*specification.table).table;
    const auto file = write_columns(workspace, name + "-" + std::to_string(index), {&table.column("time_s"), &table.column(specification.y_column)});
    script += fmt::format("{}{} using 1:2 with lines lw 2 lc rgb '{}' title {}", index ? ", \\\n  " : "", gnuplot_quoted(file.string()),
                          line_colours[index % std::size(line_colours)], gnuplot_quoted(runs[index]->legend));
  }
  return run_gnuplot(workspace.directory(), name, script + "\n");
}

Figure series_figure(const std::vector<RunData>& runs, const SeriesSpecification& specification, PlotWorkspace& workspace) {
  Figure figure{specification.id, specification.title, specification.caption, ""};
  std::vector<const RunData*> plotted;
  std::vector<std::string> reasons, missing;
  for (const auto& run : runs) {
    const OptionalTable& table = run.*specification.table;
    if (table.has_rows()) {
      plotted.push_back(&run);
      continue;
    }
    const std::string reason = table.table ? specification.none_note : table.absent_reason;
    reasons.push_back(reason);
    missing.push_back(fmt::format("{}: {}", run.legend, reason));
  }
  if (plotted.empty()) {
    figure.body = absent_everywhere_note(runs, reasons);
    return figure;
  }
  figure.body = image_html(series_plot(plotted, specification, workspace), specification.title);
  if (!missing.empty()) figure.body += note_html(fmt::format("Not plotted: {}.", fmt::join(missing, "; ")));
  return figure;
}

// The energy budget columns of one run: released potential energy, kinetic
// energy, every other column as written, and the balance total(t) − total(0).
struct EnergyBudget {
  std::vector<std::string> titles;
  std::vector<std::vector<double>> columns;  // the first is time
};

// "dissipated_rolling_resistance_J" -> "dissipated by rolling resistance"; "elastic_J" -> "elastic".
std::string energy_title(std::string name) {
  if (name.ends_with("_J")) name.resize(name.size() - 2);
  if (name.starts_with("dissipated_")) name = "dissipated by " + name.substr(11);
  std::replace(name.begin(), name.end(), '_', ' ');
  return name;
}

EnergyBudget energy_budget(const CsvTable& table) {
  EnergyBudget budget;
  const auto& time = table.column("time_s");
  budget.titles.push_back("time_s");
  budget.columns.push_back(time);
  const auto has = [&](const char* name) { return table.has(name); };
  const auto relative = [&](const char* name, double sign) {
    std::vector<double> values = table.column(name);
    const double start = values.empty() ? 0.0 : values.front();
    for (double& value : values) value = sign * (value - start);
    return values;
  };
  if (has("potential_J")) {
    budget.titles.push_back("potential energy released (E_p(0) - E_p(t))");
    budget.columns.push_back(relative("potential_J", -1.0));
  }
  if (has("kinetic_translation_J") && has("kinetic_rotation_J")) {
    std::vector<double> kinetic = table.column("kinetic_translation_J");
    const auto& rotation = table.column("kinetic_rotation_J");
    for (std::size_t row = 0; row < kinetic.size(); ++row) kinetic[row] += rotation[row];
    budget.titles.push_back("kinetic (translation + rotation)");
    budget.columns.push_back(kinetic);
  }
  for (const auto& name : table.header) {
    if (name == "time_s" || name == "potential_J" || name == "total_J" || name == "kinetic_translation_J" ||
        name == "kinetic_rotation_J" || table.texts.contains(name))
      continue;
    budget.titles.push_back(energy_title(name));
    budget.columns.push_back(table.column(name));
  }
  if (has("total_J")) {
    budget.titles.push_back("balance: total(t) - total(0)");
    budget.columns.push_back(relative("total_J", 1.0));
  }
  return budget;
}

std::string energy_plot(const RunData& run, PlotWorkspace& workspace) {
  const std::string name = workspace.unique_name("energy");
  const EnergyBudget budget = energy_budget(*run.energy.table);
  std::vector<const std::vector<double>*> columns;
  for (const auto& column : budget.columns) columns.push_back(&column);
  const auto file = write_columns(workspace, name, columns);
  std::string script = png_terminal(workspace.directory(), name, 700, 460);
  script += fmt::format("set title {}\nset xlabel 'time, s'\nset ylabel 'energy, J'\nset grid\nset key outside below\n"
                        "set format y '%.3g'\nplot ",
                        gnuplot_quoted(run.legend));
  for (std::size_t column = 1; column < budget.columns.size(); ++column) {
    const bool balance = column + 1 == budget.columns.size() && run.energy.table->has("total_J");
    script += fmt::format("{}{} using 1:{} with lines lw {} {} title {}", column > 1 ? ", \\\n  " : "", gnuplot_quoted(file.string()),
                          column + 1, balance ? 3 : 2, balance ? "dt 2 lc rgb 'black'" : "",
                          gnuplot_quoted(budget.titles[column]));
  }
  return run_gnuplot(workspace.directory(), name, script + "\n");
}

}  // namespace

std::string image_html(const std::string& png_bytes, const std::string& alt_text) {
  return fmt::format("<img alt=\"{}\" src=\"data:image/png;base64,{}\">", escape_html(alt_text), base64_encode(png_bytes));
}

std::string note_html(const std::string& text) { return fmt::format("<p class=\"note\">{}</p>", escape_html(text)); }

std::string panel_html(const std::string& id, const RunData& run, const std::string& content) {
  return fmt::format("<figure id=\"{}\">{}<figcaption>{}</figcaption></figure>\n", escape_html(id), content, escape_html(run.label));
}

std::string panels_html(const std::string& panels) { return "<div class=\"panels\">\n" + panels + "</div>\n"; }

std::string absent_everywhere_note(const std::vector<RunData>& runs, const std::vector<std::string>& reasons) {
  const std::set<std::string> distinct(reasons.begin(), reasons.end());
  if (distinct.size() == 1) {
    std::string sentence = *distinct.begin();
    if (!sentence.empty()) sentence[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(sentence[0])));
    return note_html(fmt::format("No plot: {}{}.", sentence, runs.size() > 1 ? " (every run)" : ""));
  }
  std::vector<std::string> parts;
  for (std::size_t index = 0; index < runs.size() && index < reasons.size(); ++index)
    parts.push_back(fmt::format("{}: {}", runs[index].legend, reasons[index]));
  return note_html(fmt::format("No plot: {}.", fmt::join(parts, "; ")));
}

Figure cumulative_mass_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace) {
  return series_figure(runs,
                       {"fig-cumulative-mass", "Cumulative entered mass",
                        "Mass of the balls that have entered the water up to each time (water_entry_series.csv, "
                        "cumulative_mass_kg), one line per scenario; the paper's Figs. 9 and 11.",
                        "cumulative-mass", "cumulative_mass_kg", "entered mass, kg", &RunData::entry_series,
                        "the water_entry_series.csv has no rows"},
                       workspace);
}

Figure entry_rate_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace) {
  return series_figure(runs,
                       {"fig-entry-rate", "Entry rate",
                        "Mass entering the water per second (water_entry_series.csv, entry_rate_kg_s), one line per scenario.",
                        "entry-rate", "entry_rate_kg_s", "entry rate, kg/s", &RunData::entry_series,
                        "the water_entry_series.csv has no rows"},
                       workspace);
}

Figure bonds_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace) {
  return series_figure(runs,
                       {"fig-bonds-intact", "Intact bonds",
                        "Number of bonds not yet broken (bonds_intact.csv, intact_bonds), one line per scenario.",
                        "bonds-intact", "intact_bonds", "intact bonds", &RunData::bonds_intact, "the bonds_intact.csv has no rows"},
                       workspace);
}

Figure energy_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace) {
  Figure figure{"fig-energy", "Energy budget",
                "From energy.csv: potential energy released since the start, kinetic energy, elastic energy stored in "
                "the contacts, the work dissipated by each mechanism (cumulative), energy carried away by removed balls, "
                "and the balance total(t) - total(0) (dashed), which stays near zero when energy is conserved. J.",
                ""};
  std::vector<std::string> reasons;
  std::string panels;
  for (std::size_t index = 0; index < runs.size(); ++index) {
    const RunData& run = runs[index];
    const std::string id = fmt::format("fig-energy-{}", index + 1);
    if (run.energy.has_rows()) {
      panels += panel_html(id, run, image_html(energy_plot(run, workspace), "energy budget of " + run.legend));
      continue;
    }
    reasons.push_back(run.energy.table ? "energy.csv has no rows" : run.energy.absent_reason);
    panels += panel_html(id, run, note_html(reasons.back()));
  }
  figure.body = reasons.size() == runs.size() ? absent_everywhere_note(runs, reasons) : panels_html(panels);
  return figure;
}

}  // namespace talus::pipeline::report
