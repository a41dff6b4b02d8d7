#include "core/name_list.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace auvtrack {

std::vector<std::string> parse_name_list(std::string_view option, std::string_view text) {
  if (text.empty()) {
    throw std::invalid_argument(
        fmt::format("{}: the list is empty (leave the option out for its default)", option));
  }
  std::vector<std::string> names;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = text.find(',', begin);
    const std::string_view item = text.substr(
        begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin);
    if (item.empty()) {
      throw std::invalid_argument(fmt::format("{}: empty entry in the list '{}'", option, text));
    }
    if (std::find(names.begin(), names.end(), item) != names.end()) {
      throw std::invalid_argument(fmt::format("{}: '{}' is listed twice", option, item));
    }
    names.emplace_back(item);
    if (comma == std::string_view::npos) return names;
    begin = comma + 1;
  }
}

}  // namespace auvtrack
