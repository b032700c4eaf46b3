// gnuplot as a child process (see gnuplot.hpp): posix_spawnp with stdin from
// /dev/null and stdout/stderr to files in the temporary directory, then
// waitpid. No shell is involved, so paths need no shell quoting.
#include "pipeline/gnuplot.hpp"

#include <fmt/format.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <vector>

extern char** environ;

namespace talus::pipeline {
namespace {

std::string read_whole_file(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

// The last `limit` characters of gnuplot's stderr, for error messages.
std::string tail_of(const std::string& text, std::size_t limit = 2000) {
  return text.size() <= limit ? text : "..." + text.substr(text.size() - limit);
}

// Spawns `gnuplot script` and returns its wait status; throws PlotError when it cannot start.
int spawn_and_wait(const std::filesystem::path& script, const std::filesystem::path& out, const std::filesystem::path& err) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::string program = "gnuplot", script_text = script.string();
  std::array<char*, 3> arguments{program.data(), script_text.data(), nullptr};
  pid_t child = 0;
  const int spawned = posix_spawnp(&child, "gnuplot", &actions, nullptr, arguments.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw PlotError(fmt::format("cannot run gnuplot: {} (install the Debian package gnuplot-nox, e.g. with "
                                "scripts/install-deps.sh)",
                                std::strerror(spawned)));
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0) {
    if (errno != EINTR) throw PlotError(fmt::format("waiting for gnuplot failed: {}", std::strerror(errno)));
  }
  return status;
}

}  // namespace

TemporaryDirectory::TemporaryDirectory(std::string_view label) {
  std::string pattern = (std::filesystem::temp_directory_path() / fmt::format("talus-{}-XXXXXX", label)).string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (::mkdtemp(buffer.data()) == nullptr) {
    throw PlotError(fmt::format("cannot create a temporary directory '{}': {}", pattern, std::strerror(errno)));
  }
  path_ = buffer.data();
}

TemporaryDirectory::~TemporaryDirectory() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

std::filesystem::path TemporaryDirectory::write(const std::string& name, const std::string& text) const {
  const auto file = path_ / name;
  std::ofstream stream(file, std::ios::binary);
  stream << text;
  stream.close();
  if (!stream) throw PlotError(fmt::format("cannot write the temporary file '{}'", file.string()));
  return file;
}

std::string run_gnuplot(const TemporaryDirectory& directory, const std::string& name, const std::string& script_text) {
  const auto script = directory.write(name + ".gp", script_text);
  const auto png = directory.path() / (name + ".png");
  const auto err = directory.path() / (name + ".stderr");
  const int status = spawn_and_wait(script, directory.path() / (name + ".stdout"), err);
  const std::string messages = read_whole_file(err);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                              : fmt::format("signal {}", WIFSIGNALED(status) ? WTERMSIG(status) : -1);
    throw PlotError(fmt::format("gnuplot failed on figure '{}' ({}):\n{}", name, how, tail_of(messages)));
  }
  std::string bytes = read_whole_file(png);
  if (bytes.size() < 8 || bytes.compare(1, 3, "PNG") != 0) {
    throw PlotError(fmt::format("gnuplot wrote no PNG for figure '{}':\n{}", name, tail_of(messages)));
  }
  return bytes;
}

std::string png_terminal(const TemporaryDirectory& directory, const std::string& name, int width_px, int height_px) {
  return fmt::format("set terminal pngcairo noenhanced font 'sans,10' size {},{} background rgb 'white'\n"
                     "set output {}\nset encoding utf8\n",
                     width_px, height_px, gnuplot_quoted((directory.path() / (name + ".png")).string()));
}

std::string gnuplot_quoted(std::string_view text) {
  std::string quoted = "'";
  for (const char character : text) {
    if (character == '\n') continue;
    quoted += character;
    if (character == '\'') quoted += '\'';
  }
  return quoted + "'";
}

std::string base64_encode(std::string_view bytes) {
  static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string encoded;
  encoded.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t index = 0;
  for (; index + 2 < bytes.size(); index += 3) {
    const auto triple = (static_cast<unsigned char>(bytes[index]) << 16) | (static_cast<unsigned char>(bytes[index + 1]) << 8) |
                        static_cast<unsigned char>(bytes[index + 2]);
    for (const int shift : {18, 12, 6, 0}) encoded += alphabet[(triple >> shift) & 63];
  }
  const std::size_t rest = bytes.size() - index;
  if (rest > 0) {
    unsigned triple = static_cast<unsigned char>(bytes[index]) << 16;
    if (rest == 2) triple |= static_cast<unsigned char>(bytes[index + 1]) << 8;
    encoded += alphabet[(triple >> 18) & 63];
    encoded += alphabet[(triple >> 12) & 63];
    encoded += rest == 2 ? alphabet[(triple >> 6) & 63] : '=';
    encoded += '=';
  }
  return encoded;
}

}  // namespace talus::pipeline
