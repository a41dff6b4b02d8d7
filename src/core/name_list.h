// The comma-separated lists that options take (--tasks, --algos): one parser, so that every list
// refuses the same mistakes with the same words.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace auvtrack {

// The entries of `text` in order. Throws std::invalid_argument("<option>: ...") for an empty
// list, an empty entry ("a,,b", a leading or trailing comma) or an entry given twice.
std::vector<std::string> parse_name_list(std::string_view option, std::string_view text);

}  // namespace auvtrack
