// Plots for `talus report` are drawn by gnuplot (Debian's gnuplot-nox), run as
// a child process: each figure's script and data go to files in a private
// temporary directory, gnuplot writes a PNG there, and the PNG is embedded in
// the page as base64. A failing gnuplot is reported with its stderr. Nothing
// here knows about runs; the figure builders (report_*_figures.cpp) write the
// scripts.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace talus::pipeline {

// gnuplot missing or failing: not bad input, so the command line exits 1.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A fresh private directory (mkdtemp under the system temporary folder),
// removed with its contents on destruction.
class TemporaryDirectory {
 public:
  explicit TemporaryDirectory(std::string_view label);
  ~TemporaryDirectory();
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // Writes `text` to path()/name and returns the full path.
  std::filesystem::path write(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

// Runs `gnuplot SCRIPT` with `script_text` saved as `name`.gp in `directory`;
// the script must write `name`.png there (see png_terminal). Returns the PNG's
// bytes. Throws PlotError when gnuplot cannot be started, exits non-zero or
// writes no PNG, quoting gnuplot's stderr.
std::string run_gnuplot(const TemporaryDirectory& directory, const std::string& name, const std::string& script_text);

// "set terminal pngcairo ... size W,H; set output '<directory>/<name>.png'".
std::string png_terminal(const TemporaryDirectory& directory, const std::string& name, int width_px, int height_px);

// A gnuplot single-quoted string literal ('' inside stands for ').
std::string gnuplot_quoted(std::string_view text);

// RFC 4648 base64 (with padding), for data: URIs.
std::string base64_encode(std::string_view bytes);

}  // namespace talus::pipeline
