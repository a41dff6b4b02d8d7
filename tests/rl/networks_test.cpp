#include "rl/networks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include "rl/agent.h"
#include "rl/replay_buffer.h"

namespace auvtrack::rl {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST(SquashedGaussianTest, LogProbMatchesTheNumericalDensityOfTanhZ) {
  const double mean = 0.3, log_std = std::log(0.7);
  const double sigma = std::exp(log_std);
  for (double a : {-0.95, -0.5, 0.0, 0.2, 0.7, 0.99}) {
    const double z = std::atanh(a);
    const double h = 1e-6;
    // P(tanh(Z) ∈ [a − h, a + h]) / 2h from the Gaussian CDF.
    const double numeric = (normal_cdf((std::atanh(a + h) - mean) / sigma) -
                            normal_cdf((std::atanh(a - h) - mean) / sigma)) /
                           (2 * h);
    const torch::Tensor lp = squashed_gaussian_log_prob(
        torch::full({1, 1}, z, torch::kDouble), torch::full({1, 1}, mean, torch::kDouble),
        torch::full({1, 1}, log_std, torch::kDouble));
    EXPECT_NEAR(std::exp(lp.item<double>()), numeric, 1e-6 * std::max(1.0, numeric)) << "a = " << a;
  }
}

TEST(SquashedGaussianTest, DensityIntegratesToOne) {
  const int n = 200000;
  const torch::Tensor a = torch::linspace(-1 + 1e-7, 1 - 1e-7, n, torch::kDouble);
  const torch::Tensor z = torch::atanh(a).unsqueeze(-1);
  const torch::Tensor lp =
      squashed_gaussian_log_prob(z, torch::full_like(z, -0.4), torch::full_like(z, std::log(0.5)));
  const double integral = torch::trapezoid(lp.exp(), a).item<double>();
  EXPECT_NEAR(integral, 1.0, 1e-3);
}

TEST(SquashedGaussianTest, GradientMatchesFiniteDifferences) {
  torch::Tensor mean = torch::full({1, 1}, 0.2, torch::kDouble).set_requires_grad(true);
  torch::Tensor log_std = torch::full({1, 1}, -0.3, torch::kDouble).set_requires_grad(true);
  const torch::Tensor z = torch::full({1, 1}, 0.9, torch::kDouble);
  squashed_gaussian_log_prob(z, mean, log_std).sum().backward();
  const double h = 1e-6;
  auto f = [&](double m, double s) {
    return squashed_gaussian_log_prob(z, torch::full({1, 1}, m, torch::kDouble),
                                      torch::full({1, 1}, s, torch::kDouble))
        .item<double>();
  };
  EXPECT_NEAR(mean.grad().item<double>(), (f(0.2 + h, -0.3) - f(0.2 - h, -0.3)) / (2 * h), 1e-6);
  EXPECT_NEAR(log_std.grad().item<double>(), (f(0.2, -0.3 + h) - f(0.2, -0.3 - h)) / (2 * h), 1e-6);
}

TEST(ActorTest, SampleShapesRangeAndSharedIndex) {
  torch::manual_seed(1);
  for (bool shared : {true, false}) {
    MultiAgentActor actor(ActorShape{.num_agents = 3,
                                     .observation_size = 5,
                                     .hidden_sizes = {16, 16},
                                     .head = ActorHead::kSquashedGaussian,
                                     .shared = shared});
    const torch::Tensor obs = torch::zeros({4, 3, 5});  // identical observations
    const auto s = actor->sample(obs, torch::randn({4, 3, 1}));
    EXPECT_EQ(s.action.sizes(), (std::vector<int64_t>{4, 3, 1}));
    EXPECT_EQ(s.log_prob.sizes(), (std::vector<int64_t>{4, 3}));
    EXPECT_LE(s.action.abs().max().item<float>(), 1.0f);
    // Agents differ even on identical observations: by index (shared) or by network.
    const torch::Tensor m = actor->mean_action(obs);
    EXPECT_GT((m.select(1, 0) - m.select(1, 1)).abs().max().item<float>(), 0.0f);
  }
}

TEST(ActorTest, SharedActorWithoutIndexIsOnePolicyForAllAgents) {
  torch::manual_seed(2);
  MultiAgentActor actor(ActorShape{.num_agents = 3,
                                   .observation_size = 5,
                                   .hidden_sizes = {16, 16},
                                   .head = ActorHead::kSquashedGaussian,
                                   .shared = true,
                                   .agent_index = false});
  EXPECT_EQ(parameter_count(*actor), (5 * 16 + 16) + (16 * 16 + 16) + (16 * 2 + 2));
  const torch::Tensor obs = torch::randn({4, 3, 5});
  const torch::Tensor m = actor->mean_action(obs);
  // Swapping two agents' observations swaps their actions and nothing else.
  const torch::Tensor swapped = obs.index_select(1, torch::tensor({1, 0, 2}, torch::kLong));
  const torch::Tensor m_swapped = actor->mean_action(swapped);
  EXPECT_TRUE(torch::equal(m_swapped.select(1, 0), m.select(1, 1)));
  EXPECT_TRUE(torch::equal(m_swapped.select(1, 1), m.select(1, 0)));
  EXPECT_TRUE(torch::equal(m_swapped.select(1, 2), m.select(1, 2)));
}

TEST(CriticTest, JointCriticHasOneHeadPerRewardHead) {
  torch::manual_seed(3);
  CentralCritic critic(3, 5, 1, std::vector<int>{16}, 3);
  EXPECT_EQ(parameter_count(*critic), (3 * 6 * 16 + 16) + (16 * 3 + 3));
  EXPECT_EQ(critic->forward(torch::randn({4, 3, 5}), torch::randn({4, 3, 1})).sizes(),
            (std::vector<int64_t>{4, 3}));
}

TEST(CriticTest, AgentCentredCriticEvaluatesEachAgentOnTheInputRotatedToIt) {
  torch::manual_seed(4);
  const int agents = 3;
  CentralCritic per_agent(agents, 5, 1, std::vector<int>{16}, agents, CriticView::kAgentCentred);
  EXPECT_EQ(parameter_count(*per_agent), (agents * 6 * 16 + 16) + (16 + 1));  // one output
  const torch::Tensor obs = torch::randn({4, agents, 5});
  const torch::Tensor act = torch::randn({4, agents, 1});
  const torch::Tensor q = per_agent->forward(obs, act);
  ASSERT_EQ(q.sizes(), (std::vector<int64_t>{4, agents}));
  // Q_i is the shared network's value of the joint input that starts at agent i: rolling the
  // agents by one (agent k's data moved to slot k − 1) rolls the values the same way.
  const torch::Tensor roll = torch::tensor({1, 2, 0}, torch::kLong);
  const torch::Tensor q_rolled =
      per_agent->forward(obs.index_select(1, roll), act.index_select(1, roll));
  for (int i = 0; i < agents; ++i) {
    EXPECT_TRUE(torch::allclose(q_rolled.select(1, i), q.select(1, (i + 1) % agents)));
  }
  // Agent 1's value by hand: the joint input ordered 1, 2, 0.
  const torch::Tensor own = torch::tensor({1, 2, 0}, torch::kLong);
  torch::Tensor input = torch::cat(
      {obs.index_select(1, own).reshape({4, -1}), act.index_select(1, own).reshape({4, -1})}, -1);
  auto parameters = per_agent->parameters();  // weight, bias of the two layers
  const torch::Tensor by_hand =
      torch::linear(torch::relu(torch::linear(input, parameters[0], parameters[1])), parameters[2],
                    parameters[3])
          .squeeze(-1);
  EXPECT_TRUE(torch::allclose(q.select(1, 1), by_hand, 1e-5, 1e-6));

  // A team head is the mean of the agents' evaluations.
  CentralCritic team(agents, 5, 1, std::vector<int>{16}, 1, CriticView::kAgentCentred);
  torch::NoGradGuard no_grad;
  for (std::size_t k = 0; k < parameters.size(); ++k) team->parameters()[k].copy_(parameters[k]);
  const torch::Tensor q_team = team->forward(obs, act);
  ASSERT_EQ(q_team.sizes(), (std::vector<int64_t>{4, 1}));
  EXPECT_TRUE(torch::allclose(q_team.squeeze(-1), q.mean(-1)));
  EXPECT_THROW(CentralCritic(agents, 5, 1, std::vector<int>{16}, 2, CriticView::kAgentCentred),
               std::invalid_argument);
}

TEST(PolyakTest, MovesTargetByTau) {
  torch::manual_seed(2);
  Mlp source(3, std::vector<int>{4}, 2), target(3, std::vector<int>{4}, 2);
  const auto before = target->parameters()[0].clone();
  polyak_update(*target, *source, 0.25);
  const auto expected = 0.75 * before + 0.25 * source->parameters()[0];
  EXPECT_TRUE(torch::allclose(target->parameters()[0], expected));
  hard_update(*target, *source);
  EXPECT_TRUE(torch::equal(target->parameters()[1], source->parameters()[1]));
}

// Two identical MLPs (same seed), one of them packed with another module after it.
struct PackedPair {
  Mlp loose{nullptr}, packed{nullptr}, tail{nullptr};
  std::unique_ptr<PackedParameters> params;
  PackedPair() {
    torch::manual_seed(5);
    loose = Mlp(4, std::vector<int>{6}, 3);
    torch::manual_seed(5);
    packed = Mlp(4, std::vector<int>{6}, 3);
    tail = Mlp(3, std::vector<int>{}, 1);
    params = std::make_unique<PackedParameters>(
        std::vector<torch::nn::Module*>{packed.get(), tail.get()},
        PackedParameters::Gradients::kTrainable);
  }
};

TEST(PackedParametersTest, ParametersAreViewsOfTheBufferInModuleOrder) {
  PackedPair p;
  EXPECT_EQ(p.params->size(), (4 * 6 + 6) + (6 * 3 + 3) + (3 * 1 + 1));
  EXPECT_EQ(p.params->size(), parameter_count(*p.packed) + parameter_count(*p.tail));
  // Packing kept the values: same output as the untouched twin.
  const torch::Tensor x = torch::randn({5, 4});
  EXPECT_TRUE(torch::equal(p.packed->forward(x), p.loose->forward(x)));
  // The buffer holds the parameters in order, and writing it moves the module.
  const torch::Tensor first = p.packed->parameters()[0];
  EXPECT_TRUE(torch::equal(p.params->values().narrow(0, 0, 24).view({6, 4}), first));
  {
    torch::NoGradGuard no_grad;
    p.params->values().narrow(0, 0, 24).fill_(0.5f);
  }
  EXPECT_TRUE(torch::equal(first, torch::full({6, 4}, 0.5f)));
  EXPECT_TRUE(torch::equal(p.tail->parameters()[1].reshape({1}),
                           p.params->values().narrow(0, p.params->size() - 1, 1)));
}

TEST(PackedParametersTest, GradientsLandInThePackedGradientAcrossZeroGrad) {
  PackedPair p;
  const torch::Tensor x = torch::randn({5, 4});
  for (int round = 0; round < 2; ++round) {
    p.params->zero_grad();
    for (auto& t : p.loose->parameters()) t.mutable_grad() = torch::Tensor();
    p.packed->forward(x).pow(2).sum().backward();
    p.loose->forward(x).pow(2).sum().backward();
    const torch::Tensor& grad = p.params->values().grad();
    std::int64_t offset = 0;
    for (const auto& t : p.loose->parameters()) {
      EXPECT_TRUE(torch::equal(grad.narrow(0, offset, t.numel()).view(t.sizes()), t.grad()))
          << "round " << round << " offset " << offset;
      offset += t.numel();
    }
    // The tail got no gradient: its slots stay zero.
    EXPECT_EQ(grad.narrow(0, offset, p.params->size() - offset).abs().sum().item<float>(), 0.0f);
  }
}

TEST(PackedParametersTest, AdamOnThePackedBufferEqualsAdamPerParameter) {
  PackedPair p;
  torch::optim::Adam packed_adam(std::vector<torch::Tensor>{p.params->values()},
                                 torch::optim::AdamOptions(1e-2));
  torch::optim::Adam loose_adam(p.loose->parameters(), torch::optim::AdamOptions(1e-2));
  for (int step = 0; step < 5; ++step) {
    const torch::Tensor x = torch::randn({5, 4});
    p.params->zero_grad();
    p.packed->forward(x).pow(2).sum().backward();
    packed_adam.step();
    loose_adam.zero_grad();
    p.loose->forward(x).pow(2).sum().backward();
    loose_adam.step();
  }
  const auto a = p.packed->parameters(), b = p.loose->parameters();
  for (std::size_t k = 0; k < a.size(); ++k) {
    // Elementwise arithmetic; only how elements fall into vector lanes differs (≤ 1 ulp).
    EXPECT_TRUE(torch::allclose(a[k], b[k], 1e-6, 1e-7)) << "parameter " << k;
  }
}

TEST(PackedParametersTest, PolyakAndCopyMatchTheModuleVersions) {
  torch::manual_seed(2);
  Mlp source(3, std::vector<int>{4}, 2), target(3, std::vector<int>{4}, 2);
  Mlp loose_target(3, std::vector<int>{4}, 2);
  hard_update(*loose_target, *target);
  const PackedParameters source_params({source.get()}, PackedParameters::Gradients::kTrainable);
  const PackedParameters target_params({target.get()}, PackedParameters::Gradients::kFrozen);
  EXPECT_FALSE(target->parameters()[0].requires_grad());
  EXPECT_TRUE(source->parameters()[0].requires_grad());
  polyak_update(target_params, source_params, 0.25);
  polyak_update(*loose_target, *source, 0.25);
  for (std::size_t k = 0; k < target->parameters().size(); ++k) {
    // The same elementwise ops; vector lanes may fuse a multiply-add the tail does not.
    EXPECT_TRUE(
        torch::allclose(target->parameters()[k], loose_target->parameters()[k], 1e-6, 1e-7));
  }
  hard_update(target_params, source_params);
  for (std::size_t k = 0; k < target->parameters().size(); ++k) {
    EXPECT_TRUE(torch::equal(target->parameters()[k], source->parameters()[k]));
  }
}

TEST(PackedParametersTest, PerTensorOptimiserStateIsRefusedWithAMessage) {
  // A checkpoint of the earlier layout: Adam over each parameter tensor of a network.
  PackedPair p;
  torch::optim::Adam loose_adam(p.loose->parameters(), torch::optim::AdamOptions(1e-2));
  loose_adam.zero_grad();
  p.loose->forward(torch::randn({5, 4})).sum().backward();
  loose_adam.step();
  torch::serialize::OutputArchive out;
  save_optimizer(out, "critic_optimizer", loose_adam);
  std::stringstream bytes;
  out.save_to(bytes);
  torch::serialize::InputArchive in;
  in.load_from(bytes);
  torch::optim::Adam packed_adam(std::vector<torch::Tensor>{p.params->values()},
                                 torch::optim::AdamOptions(1e-2));
  try {
    load_optimizer(in, "critic_optimizer", packed_adam);
    ADD_FAILURE() << "loaded per-tensor state into the packed optimiser";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'critic_optimizer' does not fit this optimiser"),
              std::string::npos)
        << e.what();
  }
}

TEST(ReplayBufferTest, WrapsAroundAndSamplesOnlyFilledRows) {
  ReplayBuffer buffer(5, 2, 3, 1, 1);
  EXPECT_EQ(buffer.bytes_per_transition(), (2 * 2 * 3 + 2 + 1 + 1) * 4);
  std::vector<float> obs(2 * 3), act(2), rew(1), term(1);
  auto add = [&](float value) {
    std::fill(obs.begin(), obs.end(), value);
    std::fill(act.begin(), act.end(), value);
    rew[0] = value;
    term[0] = 0.0f;
    buffer.add(1, obs.data(), act.data(), rew.data(), obs.data(), term.data());
  };
  for (int k = 0; k < 3; ++k) add(static_cast<float>(k));
  Rng rng(1);
  EXPECT_EQ(buffer.size(), 3);
  auto batch = buffer.sample(200, rng);
  EXPECT_LE(batch.rewards.max().item<float>(), 2.0f);  // rows 3, 4 never written
  for (int k = 3; k < 8; ++k) add(static_cast<float>(k));
  EXPECT_EQ(buffer.size(), 5);
  EXPECT_EQ(buffer.position(), 3);
  batch = buffer.sample(500, rng);
  EXPECT_GE(batch.rewards.min().item<float>(), 3.0f);  // 0..2 overwritten
  EXPECT_LE(batch.rewards.max().item<float>(), 7.0f);
  EXPECT_TRUE(torch::equal(batch.observations.select(2, 0).select(1, 0), batch.rewards.squeeze(1)));
  ReplayBuffer empty(4, 1, 1, 1, 1);
  EXPECT_THROW(empty.sample(1, rng), std::logic_error);
}

}  // namespace
}  // namespace auvtrack::rl
