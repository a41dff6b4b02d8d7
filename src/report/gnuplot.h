// gnuplot as a subprocess: finding it, quoting for its scripts, and drawing one figure whose
// script and data files stay beside the images (docs/figures.md).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace auvtrack::report {

// The gnuplot executable: $AUVTRACK_GNUPLOT when set (a path, or a name looked up on PATH),
// else `gnuplot` on PATH. Throws std::runtime_error naming the Debian package when none runs.
std::filesystem::path find_gnuplot();

// `text` as a gnuplot single-quoted string: no escapes are interpreted inside one, '' is a quote.
std::string gnuplot_quote(std::string_view text);

// A number for a gnuplot data file: shortest round-trip form, NaN (gnuplot's missing value)
// for NaN and inf.
std::string data_number(double value);

// The files of one figure F.<ext>: the script F.gp, data files F.<part>.dat and the images.
// Everything is written into a private staging folder beside the output; draw() runs the script
// there and moves the files into place only when gnuplot succeeded, so the script is proven to
// run standalone in the output folder and a failure leaves nothing behind.
class FigureFiles {
 public:
  // `out` must end in `extension` (".png", ".gif"); its folder must exist.
  FigureFiles(const std::filesystem::path& out, std::string_view extension);
  ~FigureFiles();  // removes the staging folder
  FigureFiles(const FigureFiles&) = delete;
  FigureFiles& operator=(const FigureFiles&) = delete;

  // The name of a file of this figure, relative to the output folder: "F" + suffix.
  std::string name(std::string_view suffix) const { return stem_ + std::string(suffix); }
  // Adds a data file F.<part>.dat with `contents`; returns its name.
  std::string add_data(std::string_view part, const std::string& contents);
  // Writes the script F.gp, runs gnuplot on it, checks that every file of `images` (names from
  // name()) was written and is not empty, and moves data, script and images into the output
  // folder, `images`' first entry last. Throws std::runtime_error with gnuplot's stderr.
  void draw(const std::string& script, const std::vector<std::string>& images);

 private:
  std::filesystem::path out_dir_;
  std::string stem_;
  std::filesystem::path staging_;
  std::vector<std::string> data_files_;
};

// Pieces of the generated scripts.
// The opening comment: what the script draws, the command that wrote it, how to redraw.
std::string script_header(const FigureFiles& files, std::string_view what, std::string_view command,
                          std::string_view images);
// "plot c1, c2, ..." with one clause per line.
std::string plot_command(const std::vector<std::string>& clauses);
// Draws `plot` (a complete plot command) as F.png (pngcairo) and again as F.svg.
std::string png_and_svg(const FigureFiles& files, int width, int height, const std::string& plot);
// The same for a rows × columns multiplot: `panels` (the settings and plot command of every
// panel, in order) is drawn once per terminal, under `title`.
std::string png_and_svg_multiplot(const FigureFiles& files, int width, int height, int rows,
                                  int columns, const std::string& title, const std::string& panels);
// Colours of the series of a figure (curves, bars), cycled.
const char* series_colour(std::size_t i);

// Runs `gnuplot script_name` in `working_dir` (a ChildProcess, src/core/subprocess.h); throws
// std::runtime_error with the exit status and the tail of gnuplot's stderr when it fails.
void run_gnuplot(const std::filesystem::path& working_dir, const std::string& script_name);

}  // namespace auvtrack::report
