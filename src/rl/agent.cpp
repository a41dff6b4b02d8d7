#include "rl/agent.h"

#include <fmt/format.h>

#include <stdexcept>

namespace auvtrack::rl {

void save_module(torch::serialize::OutputArchive& archive, const std::string& prefix,
                 const torch::nn::Module& module) {
  for (const auto& item : module.named_parameters()) {
    // A copy with its own storage: packed parameters are views of one buffer (networks.h).
    archive.write(prefix + "/" + item.key(), item.value().detach().clone());
  }
  for (const auto& item : module.named_buffers()) {
    archive.write(prefix + "/" + item.key(), item.value(), /*is_buffer=*/true);
  }
}

void load_module(torch::serialize::InputArchive& archive, const std::string& prefix,
                 torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  auto load_into = [&](const std::string& key, torch::Tensor& dst, bool is_buffer) {
    torch::Tensor t;
    if (!archive.try_read(prefix + "/" + key, t, is_buffer)) {
      throw std::runtime_error(fmt::format("tensor '{}/{}' is missing", prefix, key));
    }
    if (t.sizes() != dst.sizes()) {
      throw std::runtime_error(fmt::format(
          "tensor '{}/{}' has shape {} but this network expects {} (another network shape?)",
          prefix, key, fmt::join(t.sizes(), "x"), fmt::join(dst.sizes(), "x")));
    }
    dst.copy_(t);
  };
  for (auto& item : module.named_parameters()) load_into(item.key(), item.value(), false);
  for (auto& item : module.named_buffers()) load_into(item.key(), item.value(), true);
}

void save_optimizer(torch::serialize::OutputArchive& archive, const std::string& prefix,
                    const torch::optim::Optimizer& optimizer) {
  torch::serialize::OutputArchive nested;
  optimizer.save(nested);
  archive.write(prefix, nested);
}

void load_optimizer(torch::serialize::InputArchive& archive, const std::string& prefix,
                    torch::optim::Optimizer& optimizer) {
  torch::serialize::InputArchive nested;
  if (!archive.try_read(prefix, nested)) {
    throw std::runtime_error(fmt::format("optimizer state '{}' is missing", prefix));
  }
  // E.g. per-parameter state from before the parameters were packed (networks.h).
  const auto refuse = [&](const char* why) {
    return std::runtime_error(
        fmt::format("optimizer state '{}' does not fit this optimiser (written by another auvtrack "
                    "version?): {}",
                    prefix, why));
  };
  try {
    optimizer.load(nested);
  } catch (const c10::Error& e) {
    throw refuse(e.what_without_backtrace());
  } catch (const std::exception& e) {
    throw refuse(e.what());
  }
}

void clip_gradients(const std::vector<torch::Tensor>& parameters, double max_norm) {
  if (max_norm > 0.0) torch::nn::utils::clip_grad_norm_(parameters, max_norm);
}

}  // namespace auvtrack::rl
