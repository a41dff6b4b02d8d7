#include "report/gnuplot.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "core/atomic_file.h"
#include "core/subprocess.h"

namespace auvtrack::report {

namespace fs = std::filesystem;

namespace {

constexpr const char* kInstallHint =
    "install the Debian package gnuplot-nox (apt-get install gnuplot-nox)";

bool is_executable_file(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error) && ::access(path.c_str(), X_OK) == 0;
}

// `name` itself when it holds a '/', else the first executable PATH entry of that name.
std::optional<fs::path> find_executable(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    if (is_executable_file(name)) return fs::path(name);
    return std::nullopt;
  }
  const char* env_path = std::getenv("PATH");
  const std::string search = env_path != nullptr ? env_path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t begin = 0;
  while (begin <= search.size()) {
    std::size_t end = search.find(':', begin);
    if (end == std::string::npos) end = search.size();
    const std::string dir = search.substr(begin, end - begin);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (is_executable_file(candidate)) return candidate;
    begin = end + 1;
  }
  return std::nullopt;
}

// The last `limit` characters of gnuplot's stderr are enough to show what went wrong.
std::string tail(const std::string& text, std::size_t limit) {
  std::string out = text.size() > limit ? "..." + text.substr(text.size() - limit) : text;
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

void write_text_file(const fs::path& path, const std::string& contents) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << contents;
  out.close();
  if (!out) {
    throw std::runtime_error(
        fmt::format("cannot write '{}': {}", path.string(), std::strerror(errno)));
  }
}

}  // namespace

fs::path find_gnuplot() {
  const char* override_path = std::getenv("AUVTRACK_GNUPLOT");
  if (override_path != nullptr && *override_path != '\0') {
    if (auto found = find_executable(override_path)) return *found;
    throw std::runtime_error(
        fmt::format("gnuplot not found: AUVTRACK_GNUPLOT='{}' is not an executable file; unset "
                    "it to use gnuplot on PATH, or {}",
                    override_path, kInstallHint));
  }
  if (auto found = find_executable("gnuplot")) return *found;
  throw std::runtime_error(fmt::format("gnuplot not found on PATH: {}", kInstallHint));
}

std::string gnuplot_quote(std::string_view text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (c == '\n' || c == '\r') {
      out += ' ';  // a string cannot span lines of a script
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string data_number(double value) {
  return std::isfinite(value) ? fmt::format("{}", value) : std::string("NaN");
}

std::string script_header(const FigureFiles& files, std::string_view what, std::string_view command,
                          std::string_view images) {
  return fmt::format(
      "# {}\n"
      "# Written by `{}`. Redraw {} from the data files beside this script, in this folder,\n"
      "# with: gnuplot {}  (restyle by editing the lines below; docs/figures.md)\n\n",
      what, command, images, files.name(".gp"));
}

std::string plot_command(const std::vector<std::string>& clauses) {
  std::string out = "plot ";
  for (std::size_t k = 0; k < clauses.size(); ++k) {
    out += clauses[k];
    out += k + 1 < clauses.size() ? ", \\\n     " : "\n";
  }
  return out;
}

const char* series_colour(std::size_t i) {
  static constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                             "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  return kColours[i % std::size(kColours)];
}

std::string png_and_svg_multiplot(const FigureFiles& files, int width, int height, int rows,
                                  int columns, const std::string& title,
                                  const std::string& panels) {
  std::string out;
  const std::string layout =
      fmt::format("set multiplot layout {},{} title {}\n", rows, columns, gnuplot_quote(title));
  out +=
      fmt::format("\nset terminal pngcairo size {},{} noenhanced font 'Sans,11'\nset output {}\n",
                  width, height, gnuplot_quote(files.name(".png")));
  out += layout + panels + "unset multiplot\n";
  out += fmt::format(
      "set terminal svg size {},{} dynamic noenhanced font 'Sans,11' background rgb 'white'\n"
      "set output {}\n",
      width, height, gnuplot_quote(files.name(".svg")));
  out += layout + panels + "unset multiplot\nunset output\n";
  return out;
}

std::string png_and_svg(const FigureFiles& files, int width, int height, const std::string& plot) {
  return fmt::format(
      "\nset terminal pngcairo size {0},{1} noenhanced font 'Sans,11'\n"
      "set output {2}\n"
      "{4}"
      "set terminal svg size {0},{1} dynamic noenhanced font 'Sans,11' background rgb 'white'\n"
      "set output {3}\n"
      "replot\n"
      "unset output\n",
      width, height, gnuplot_quote(files.name(".png")), gnuplot_quote(files.name(".svg")), plot);
}

void run_gnuplot(const fs::path& working_dir, const std::string& script_name) {
  const fs::path gnuplot = find_gnuplot();
  const fs::path dir = fs::absolute(working_dir);
  const fs::path log = dir / ".gnuplot.log";
  std::error_code ignored;
  fs::remove(log, ignored);
  // `cd` first: the script names its data files and images relative to its own folder.
  const int status =
      ChildProcess::start({gnuplot.string(), "-e", "cd " + gnuplot_quote(dir.string()),
                           (dir / script_name).string()},
                          log)
          .wait();
  std::string errors;
  {
    std::ifstream in(log, std::ios::binary);
    errors.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  fs::remove(log, ignored);
  if (status == 0) return;
  const std::string how = status > 128 ? fmt::format("killed by signal {}", status - 128)
                                       : fmt::format("exit status {}", status);
  throw std::runtime_error(fmt::format("gnuplot failed ({}) on {}: {}", how, script_name,
                                       errors.empty() ? "(no message)" : tail(errors, 2000)));
}

FigureFiles::FigureFiles(const fs::path& out, std::string_view extension) {
  if (out.extension() != extension || out.stem().empty()) {
    throw std::invalid_argument(
        fmt::format("output '{}' must be a file name ending in {}", out.string(), extension));
  }
  out_dir_ = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(out_dir_)) {
    throw std::runtime_error(fmt::format("cannot write '{}': directory '{}' does not exist",
                                         out.string(), out_dir_.string()));
  }
  if (fs::is_directory(out)) {
    throw std::runtime_error(fmt::format("cannot write '{}': it is a directory", out.string()));
  }
  stem_ = out.stem().string();
  static std::atomic<int> counter{0};
  staging_ = out_dir_ / fmt::format(".{}.staging-{}-{}", stem_, static_cast<long>(::getpid()),
                                    counter.fetch_add(1));
  std::error_code error;
  fs::remove_all(staging_, error);
  if (!fs::create_directory(staging_, error) || error) {
    throw std::runtime_error(
        fmt::format("cannot write '{}': {}", out.string(),
                    error ? error.message() : std::string("staging folder exists")));
  }
}

FigureFiles::~FigureFiles() {
  std::error_code ignored;
  fs::remove_all(staging_, ignored);
}

std::string FigureFiles::add_data(std::string_view part, const std::string& contents) {
  const std::string file = name(fmt::format(".{}.dat", part));
  write_text_file(staging_ / file, contents);
  data_files_.push_back(file);
  return file;
}

void FigureFiles::draw(const std::string& script, const std::vector<std::string>& images) {
  const std::string script_file = name(".gp");
  write_text_file(staging_ / script_file, script);
  run_gnuplot(staging_, script_file);
  for (const std::string& image : images) {
    std::error_code error;
    if (fs::file_size(staging_ / image, error) == 0 || error) {
      throw std::runtime_error(fmt::format("gnuplot wrote no {} (running {})", image, script_file));
    }
  }
  std::vector<std::string> moves = data_files_;
  moves.push_back(script_file);
  for (std::size_t k = images.size(); k-- > 0;) moves.push_back(images[k]);
  // Only regular files are replaced: a device, FIFO or link among the outputs stops the
  // whole figure before anything moves.
  for (const std::string& file : moves) refuse_unless_regular_or_absent(out_dir_ / file);
  for (const std::string& file : moves) {
    std::error_code error;
    fs::rename(staging_ / file, out_dir_ / file, error);
    if (error) {
      throw std::runtime_error(fmt::format("cannot move output into '{}': {}",
                                           (out_dir_ / file).string(), error.message()));
    }
  }
}

}  // namespace auvtrack::report
