// replay_command.hpp: which executable answers a command line.
#include "replay_command.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace saegt::cli {
namespace {

std::string word(std::vector<std::string> args) {
  args.insert(args.begin(), "saegt");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return command_word(static_cast<int>(argv.size()), argv.data());
}

TEST(CommandWord, IsTheFirstWordAfterLogLevelOptionsOnly) {
  EXPECT_EQ(word({"replay", "c.json", "-o", "o.json"}), "replay");
  EXPECT_EQ(word({"--log-level", "debug", "replay", "c.json"}), "replay");
  EXPECT_EQ(word({"--log-level=debug", "replay"}), "replay");
  EXPECT_EQ(word({"mission", "--scenario", "replay"}), "mission");
  EXPECT_EQ(word({"--log-level", "replay", "mission"}), "mission");  // "replay" is the level
  // Anything else first goes to the full tool set, which answers it with every command.
  EXPECT_EQ(word({"--help", "replay"}), "");
  EXPECT_EQ(word({"-h"}), "");
  EXPECT_EQ(word({"--version"}), "");
  EXPECT_EQ(word({}), "");
  EXPECT_EQ(word({"--log-level"}), "");
}

}  // namespace
}  // namespace saegt::cli
