// read_text_file, through the loaders: only regular files up to the size limit are read.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "config/scenario_loader.h"
#include "config/toml_reader.h"
#include "config/train_config_loader.h"
#include "error_cases.h"

namespace auvtrack {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// A fresh directory per test, removed afterwards.
class ConfigFileKinds : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(testing::TempDir()) /
           (std::string("auvtrack_config_files_") +
            testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;
};

TEST_F(ConfigFileKinds, FifoIsRefusedWithoutWaitingForAWriter) {
  const std::string path = (dir_ / "scenario.toml").string();
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0) << std::strerror(errno);
  EXPECT_EQ(test::config_error_of([&] { load_scenario(path); }),
            "cannot read scenario file '" + path + "': is a FIFO, not a regular file");
  EXPECT_EQ(test::config_error_of([&] { load_train_config(path); }),
            "cannot read train config file '" + path + "': is a FIFO, not a regular file");
}

TEST_F(ConfigFileKinds, CharacterDeviceIsRefused) {
  // A node with the numbers of /dev/zero (1, 5), made here: it would read zeros forever.
  const std::string path = (dir_ / "zero.toml").string();
  if (::mknod(path.c_str(), S_IFCHR | 0600, makedev(1, 5)) != 0) {
    GTEST_SKIP() << "mknod is not permitted here: " << std::strerror(errno);
  }
  EXPECT_EQ(test::config_error_of([&] { load_scenario(path); }),
            "cannot read scenario file '" + path + "': is a character device, not a regular file");
}

TEST_F(ConfigFileKinds, DirectoryIsRefused) {
  EXPECT_EQ(
      test::config_error_of([&] { load_scenario(dir_.string()); }),
      "cannot read scenario file '" + dir_.string() + "': is a directory, not a regular file");
  // A run directory without config.toml names the file it looked for.
  EXPECT_THAT(test::config_error_of([&] { load_run_config(dir_.string()); }),
              HasSubstr("config.toml': No such file or directory"));
}

TEST_F(ConfigFileKinds, FileAboveTheSizeLimitIsRefused) {
  const std::filesystem::path path = dir_ / "big.toml";
  std::ofstream(path) << "# a comment\n";
  // Sparse: no disk space is used.
  std::filesystem::resize_file(path, config_detail::kMaxConfigFileBytes + 1);
  EXPECT_EQ(test::config_error_of([&] { load_scenario(path.string()); }),
            "cannot read scenario file '" + path.string() +
                "': is 16777217 bytes, more than the 16 MiB limit of config files");
  EXPECT_EQ(config_detail::kMaxConfigFileBytes, 16u << 20);
}

TEST_F(ConfigFileKinds, FileAtTheSizeLimitIsRead) {
  const std::filesystem::path path = dir_ / "limit.toml";
  std::ofstream(path) << "x";
  std::filesystem::resize_file(path, config_detail::kMaxConfigFileBytes);
  const std::string text = config_detail::read_text_file(path.string(), "test");
  EXPECT_EQ(text.size(), config_detail::kMaxConfigFileBytes);
  EXPECT_EQ(text[0], 'x');
}

}  // namespace
}  // namespace auvtrack
