#include "report/gnuplot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "report_test_util.h"

namespace auvtrack::report {
namespace {

namespace fs = std::filesystem;
using testing::error_of;
using testing::file_names;
using testing::read_text;
using testing::ScopedEnv;
using testing::ScratchDir;

TEST(ReportGnuplotTest, QuotesAndNumbers) {
  EXPECT_EQ(gnuplot_quote("plain"), "'plain'");
  EXPECT_EQ(gnuplot_quote("it's \"x\""), "'it''s \"x\"'");
  EXPECT_EQ(gnuplot_quote("two\nlines"), "'two lines'");
  EXPECT_EQ(data_number(0.1), "0.1");
  EXPECT_EQ(data_number(-20.0), "-20");
  EXPECT_EQ(data_number(std::nan("")), "NaN");
  EXPECT_EQ(data_number(INFINITY), "NaN");
}

TEST(ReportGnuplotTest, MissingGnuplotNamesThePackage) {
  {
    ScopedEnv override_path("AUVTRACK_GNUPLOT", "/nonexistent/gnuplot");
    const std::string message = error_of([] { find_gnuplot(); });
    EXPECT_NE(message.find("gnuplot not found"), std::string::npos) << message;
    EXPECT_NE(message.find("/nonexistent/gnuplot"), std::string::npos) << message;
    EXPECT_NE(message.find("apt-get install gnuplot-nox"), std::string::npos) << message;
  }
  {
    ScratchDir empty("empty-path");
    ScopedEnv no_override("AUVTRACK_GNUPLOT", std::nullopt);
    ScopedEnv path("PATH", empty.path().string());
    EXPECT_EQ(error_of([] { find_gnuplot(); }),
              "gnuplot not found on PATH: install the Debian package gnuplot-nox (apt-get "
              "install gnuplot-nox)");
  }
}

TEST(ReportGnuplotTest, OverrideFindsAnExecutable) {
  ScratchDir dir("override");
  const auto fake = testing::write_fake_gnuplot(dir.path());
  ScopedEnv override_path("AUVTRACK_GNUPLOT", fake.string());
  EXPECT_EQ(find_gnuplot(), fake);
}

TEST(ReportGnuplotTest, FigureFilesMovesEverythingIntoPlace) {
  ScratchDir dir("figure-files");
  ScopedEnv override_path("AUVTRACK_GNUPLOT", testing::write_fake_gnuplot(dir.path()).string());
  fs::create_directory(dir / "out");
  {
    FigureFiles files(dir / "out" / "fig.png", ".png");
    EXPECT_EQ(files.add_data("points", "1 2\n"), "fig.points.dat");
    files.draw("set output 'fig.png'\nset output 'fig.svg'\n",
               {files.name(".png"), files.name(".svg")});
  }
  EXPECT_EQ(file_names(dir / "out"),
            (std::vector<std::string>{"fig.gp", "fig.png", "fig.points.dat", "fig.svg"}));
  EXPECT_EQ(read_text(dir / "out" / "fig.points.dat"), "1 2\n");
  EXPECT_EQ(read_text(dir / "out" / "fig.png"), "fake\n");
}

TEST(ReportGnuplotTest, FailureLeavesNothingAndShowsStderr) {
  ScratchDir dir("failure");
  ScopedEnv override_path("AUVTRACK_GNUPLOT", testing::write_failing_gnuplot(dir.path()).string());
  fs::create_directory(dir / "out");
  const std::string message = error_of([&] {
    FigureFiles files(dir / "out" / "fig.png", ".png");
    files.add_data("points", "1 2\n");
    files.draw("plot 1\n", {files.name(".png")});
  });
  EXPECT_NE(message.find("gnuplot failed (exit status 1)"), std::string::npos) << message;
  EXPECT_NE(message.find("line 3: boom"), std::string::npos) << message;
  EXPECT_TRUE(file_names(dir / "out").empty());
}

TEST(ReportGnuplotTest, MissingImageIsAnError) {
  ScratchDir dir("no-image");
  ScopedEnv override_path("AUVTRACK_GNUPLOT", testing::write_fake_gnuplot(dir.path()).string());
  const std::string message = error_of([&] {
    FigureFiles files(dir / "fig.png", ".png");
    files.draw("set output 'fig.png'\n", {files.name(".png"), files.name(".svg")});
  });
  EXPECT_NE(message.find("gnuplot wrote no fig.svg"), std::string::npos) << message;
  EXPECT_EQ(file_names(dir.path()), (std::vector<std::string>{"fake-gnuplot"}));
}

TEST(ReportGnuplotTest, OutputPathIsChecked) {
  ScratchDir dir("paths");
  EXPECT_NE(error_of([&] { FigureFiles(dir / "fig.jpg", ".png"); })
                .find("must be a file name "
                      "ending in .png"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { FigureFiles(dir / "nodir" / "fig.png", ".png"); }).find("does not exist"),
      std::string::npos);
  fs::create_directory(dir / "d.png");
  EXPECT_NE(error_of([&] { FigureFiles(dir / "d.png", ".png"); }).find("is a directory"),
            std::string::npos);
}

TEST(ReportGnuplotTest, RealGnuplotRunsAScript) {
  if (!testing::real_gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  ScratchDir dir("real");
  ScopedEnv no_override("AUVTRACK_GNUPLOT", std::nullopt);
  {
    FigureFiles files(dir / "it's.png", ".png");
    const std::string data = files.add_data("line", "0 0\n1 1\n");
    files.draw(png_and_svg(files, 300, 200, plot_command({gnuplot_quote(data) + " with lines"})),
               {files.name(".png"), files.name(".svg")});
  }
  EXPECT_EQ(read_text(dir / "it's.png").substr(1, 3), "PNG");
  EXPECT_NE(read_text(dir / "it's.svg").find("<svg"), std::string::npos);
  EXPECT_THROW(run_gnuplot(dir.path(), "nosuch.gp"), std::runtime_error);
}

}  // namespace
}  // namespace auvtrack::report
