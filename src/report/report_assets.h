// What report.html inlines (src/report/html_report.h): the page's own script and style, and
// the charting library (uPlot, from the npm registry at the version report-assets/package-lock.json
// pins) when the build had it. Generated into the build by cmake/embed_report_assets.cmake.
#pragma once

#include <string_view>

namespace auvtrack::report {

struct ReportAssets {
  std::string_view page_js;
  std::string_view page_css;
  bool charts = false;          // false: built where npm or the registry was not available
  std::string_view chart_name;  // "uPlot 1.6.32"
  std::string_view chart_js;
  std::string_view chart_css;
  std::string_view chart_license;
};

const ReportAssets& report_assets();

}  // namespace auvtrack::report
