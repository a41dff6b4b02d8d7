#include "core/name_list.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace auvtrack {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_name_list("--tasks", text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(NameListTest, EntriesInOrder) {
  EXPECT_EQ(parse_name_list("--algos", "masac,lgvf,mappo"),
            (std::vector<std::string>{"masac", "lgvf", "mappo"}));
  EXPECT_EQ(parse_name_list("--algos", "lgvf"), (std::vector<std::string>{"lgvf"}));
}

// An empty list is an error, not "everything" (the option's default is left out instead).
TEST(NameListTest, EmptyListsEntriesAndRepeatsAreRefusedNamingTheOption) {
  EXPECT_EQ(error_of(""), "--tasks: the list is empty (leave the option out for its default)");
  EXPECT_EQ(error_of(","), "--tasks: empty entry in the list ','");
  EXPECT_EQ(error_of("paper,"), "--tasks: empty entry in the list 'paper,'");
  EXPECT_EQ(error_of(",paper"), "--tasks: empty entry in the list ',paper'");
  EXPECT_EQ(error_of("a,,b"), "--tasks: empty entry in the list 'a,,b'");
  EXPECT_EQ(error_of("a,b,a"), "--tasks: 'a' is listed twice");
}

}  // namespace
}  // namespace auvtrack
