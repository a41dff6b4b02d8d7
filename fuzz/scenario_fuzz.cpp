// libFuzzer target: parse_scenario on arbitrary text. A ConfigError is the documented answer to
// a bad file; a crash, a sanitizer report, any other exception or a hang is a finding. An
// accepted scenario must also survive the writer's round trip exactly (scenario_loader.h:
// parse_scenario(scenario_to_toml(s)) == s). An accepted distribution also draws an instance of
// each split (the draw every caller makes, sim/instance_feasibility.h): a distribution that
// cannot be satisfied is a ConfigError, and a drawn instance is a fixed scenario with the same
// round trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "config/scenario_loader.h"
#include "sim/instance_feasibility.h"

namespace {

void check_round_trip(const auvtrack::Scenario& scenario) {
  const std::string written = auvtrack::scenario_to_toml(scenario);
  if (auvtrack::scenario_to_toml(auvtrack::parse_scenario(written, "written.toml")) != written) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auvtrack::Scenario scenario;
  try {
    scenario = auvtrack::parse_scenario(text, "fuzz.toml");
  } catch (const auvtrack::ConfigError&) {
    return 0;
  }
  check_round_trip(scenario);
  if (!scenario.distribution) return 0;
  for (const auvtrack::InstanceSplit split :
       {auvtrack::InstanceSplit::kTest, auvtrack::InstanceSplit::kTrain}) {
    auvtrack::InstanceDraw draw;
    try {
      draw = auvtrack::draw_checked_instance(scenario, split, 7);
    } catch (const auvtrack::ConfigError&) {
      return 0;  // no feasible instance: the documented answer
    }
    if (draw.scenario.distribution) std::abort();  // an instance is a fixed scenario
    check_round_trip(draw.scenario);
  }
  return 0;
}
