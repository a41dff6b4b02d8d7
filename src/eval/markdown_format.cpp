#include "eval/markdown_format.h"

#include <fmt/format.h>

namespace auvtrack {

std::string fixed_or_dash(const nlohmann::json& value, int digits) {
  return value.is_number() ? fmt::format("{:.{}f}", value.get<double>(), digits) : std::string("–");
}

std::string with_ci(const nlohmann::json& summary, int digits) {
  return fmt::format("{} [{}, {}]", fixed_or_dash(summary.at("mean"), digits),
                     fixed_or_dash(summary.at("ci95").at(0), digits),
                     fixed_or_dash(summary.at("ci95").at(1), digits));
}

}  // namespace auvtrack
