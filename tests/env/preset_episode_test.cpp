// Every scenario preset (scenarios/*.toml) loads and runs a whole episode under every built-in
// policy.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "config/scenario_loader.h"
#include "control/policy.h"
#include "env/tracking_env.h"

namespace auvtrack {
namespace {

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const PresetInfo& preset : scenario_presets()) names.push_back(preset.name);
  return names;
}

class PresetEpisode : public testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(PresetEpisode, RunsToTheEnd) {
  const auto& [preset, policy_name] = GetParam();
  const Scenario s = load_scenario(preset);
  TrackingEnv env(s);
  env.reset(777);
  std::unique_ptr<Policy> policy = make_builtin_policy(policy_name, s);
  policy->reset(env, 777);
  std::vector<double> yaw(env.num_agents());
  std::vector<float> obs(static_cast<std::size_t>(env.num_agents()) * env.observation_size());
  int decisions = 0;
  while (!env.done()) {
    policy->act(env, yaw);
    for (double w : yaw) {
      ASSERT_GE(w, s.auv.yaw_rate_min_radps);
      ASSERT_LE(w, s.auv.yaw_rate_max_radps);
    }
    env.step(std::span<const double>(yaw));
    env.write_observations(obs.data());
    for (float x : obs) ASSERT_TRUE(std::isfinite(x)) << decisions;
    ++decisions;
  }
  EXPECT_GT(decisions, 0);
  EXPECT_LE(decisions, s.time.max_decisions);
  EXPECT_EQ(env.world().auvs.size(), static_cast<std::size_t>(s.num_auvs()));
}

std::string ParamName(const testing::TestParamInfo<PresetEpisode::ParamType>& info) {
  std::string name = std::get<0>(info.param) + "_" + std::get<1>(info.param);
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(EveryPresetAndPolicy, PresetEpisode,
                         testing::Combine(testing::ValuesIn(PresetNames()),
                                          testing::ValuesIn(builtin_policy_names())),
                         ParamName);

}  // namespace
}  // namespace auvtrack
