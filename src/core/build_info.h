// What build this is, for the provenance of reports (report.json, suite.json, sweep.json).
#pragma once

namespace auvtrack {

// The git commit the build was made from (12 hex digits; "-modified" when the checkout's
// tracked files differed from it; "unknown" outside a git checkout). cmake/build_info.cmake
// writes its definition at every build.
const char* build_commit();

}  // namespace auvtrack
