// The reliability of a training run's files: the folder lock, a full disk, damaged
// checkpoints, the non-finite-loss stop, resume refusals, and the checkpoint header reader.
#include "rl/training_run.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/statvfs.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "rl/checkpoint.h"
#include "rl/learned_policy.h"
#include "rl/run_files.h"
#include "rl/trainer.h"
#include "rl/zip_integrity.h"
#include "run_fixtures.h"

namespace auvtrack::rl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace auvtrack::rl::test;

// Files whose name holds ".tmp-" (an atomic write's temporary) anywhere below `dir`.
std::vector<fs::path> temporaries(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) found.push_back(e.path());
  }
  return found;
}

// A tmpfs of `size` mounted on a fresh folder for the life of the object; skipped (the caller
// checks mounted()) where mounting is not permitted.
class SmallDisk {
 public:
  SmallDisk(const std::string& name, const std::string& size) : dir_(fresh_dir(name)) {
    fs::create_directories(dir_);
    const std::string options = "size=" + size;
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, options.c_str()) == 0) {
      mounted_ = true;
    } else {
      reason_ = std::strerror(errno);
    }
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  bool mounted() const { return mounted_; }
  const std::string& reason() const { return reason_; }
  const fs::path& dir() const { return dir_; }
  // Fills the disk until `left` bytes are free.
  void fill_leaving(std::uintmax_t left) {
    struct statvfs s {};
    ASSERT_EQ(::statvfs(dir_.c_str(), &s), 0);
    const std::uintmax_t free = static_cast<std::uintmax_t>(s.f_bavail) * s.f_bsize;
    ASSERT_GT(free, left);
    std::ofstream(dir_ / "filler", std::ios::binary) << std::string(free - left, 'x');
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string reason_;
};

#define SKIP_UNLESS_MOUNTED(disk)                                                       \
  if (!(disk).mounted()) {                                                              \
    GTEST_SKIP() << "cannot mount a tmpfs for the disk-full case: " << (disk).reason(); \
  }

TEST(RunFilesTest, ANonRegularTargetIsRefusedAndKept) {
  const fs::path dir = fresh_dir("fifo");
  fs::create_directories(dir);
  const fs::path fifo = dir / "checkpoint.pt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0) << std::strerror(errno);
  try {
    write_run_file(fifo, "contents");
    ADD_FAILURE() << "a FIFO was replaced";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a FIFO"));
  }
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  std::size_t left = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++left;
  EXPECT_EQ(left, 1u) << "a temporary file was left";
}

TEST(TrainingRunTest, ASecondRunOnTheSameFolderIsRefusedNamingIt) {
  const fs::path dir = fresh_dir("locked");
  const auto first = TrainingRun::start(tiny_run(), dir, quiet());
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      if (attempt == 0) {
        TrainingRun::start(tiny_run(), dir, quiet());
      } else {
        TrainingRun::resume(dir, quiet());
      }
      ADD_FAILURE() << "a second run took the folder";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr("another `auvtrack train` is working in " + dir.string()));
    }
  }
  EXPECT_EQ(first->train().episodes, 4);
}

TEST(TrainingRunTest, AFullDiskEndsTheRunWithTheFileAndTheCause) {
  SmallDisk disk("full_first", "96k");
  SKIP_UNLESS_MOUNTED(disk);
  const fs::path dir = disk.dir() / "run";
  try {
    train_new_run(tiny_run(), dir, quiet());
    ADD_FAILURE() << "trained onto a full disk";
  } catch (const RunFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir.string()));
    EXPECT_THAT(e.what(), HasSubstr(std::strerror(ENOSPC)));
  }
  EXPECT_FALSE(fs::exists(dir / kCheckpointFile));
  EXPECT_TRUE(temporaries(dir).empty());
}

TEST(TrainingRunTest, AFullDiskKeepsThePreviousCheckpoint) {
  SmallDisk disk("full_later", "16m");
  SKIP_UNLESS_MOUNTED(disk);
  const fs::path dir = disk.dir() / "run";
  train_new_run(tiny_run(), dir, quiet());
  const std::string checkpoint = read_bytes(dir / kCheckpointFile);
  const std::string policy = read_bytes(dir / kPolicyFile);
  disk.fill_leaving(checkpoint.size() / 2 + 64 * 1024);
  try {
    resume_run(dir, TrainOptions{std::nullopt, 6, true});
    ADD_FAILURE() << "checkpointed onto a full disk";
  } catch (const RunFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir / kCheckpointFile).string()));
    EXPECT_THAT(e.what(), HasSubstr(std::strerror(ENOSPC)));
  }
  EXPECT_EQ(read_bytes(dir / kCheckpointFile), checkpoint);
  EXPECT_EQ(read_bytes(dir / kPolicyFile), policy);
  EXPECT_TRUE(temporaries(dir).empty());
  fs::remove(disk.dir() / "filler");
  EXPECT_EQ(resume_run(dir, TrainOptions{std::nullopt, 6, true}).episodes, 6);
}

// 64 bytes flipped in the middle of a file.
void damage_middle(const fs::path& file) {
  std::string bytes = read_bytes(file);
  for (std::size_t k = bytes.size() / 2; k < bytes.size() / 2 + 64; ++k) bytes[k] ^= 0x5a;
  write_bytes(file, bytes);
}

TEST(TrainingRunTest, DamagedOrTruncatedFilesAreRefusedNamingThem) {
  const fs::path dir = fresh_dir("damaged");
  train_new_run(tiny_run(), dir, quiet());
  const std::string policy = read_bytes(dir / kPolicyFile);
  const std::string checkpoint = read_bytes(dir / kCheckpointFile);
  const auto expect_refused = [](const auto& load, const fs::path& file) {
    try {
      load();
      ADD_FAILURE() << "accepted a damaged " << file;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr("'" + file.string() + "' is corrupt or truncated"));
    }
  };
  const auto load_policy = [&] { LearnedPolicy::load(dir); };
  const auto resume = [&] { resume_run(dir, TrainOptions{std::nullopt, 6, true}); };

  damage_middle(dir / kPolicyFile);
  expect_refused(load_policy, dir / kPolicyFile);
  write_bytes(dir / kPolicyFile, policy.substr(0, policy.size() - 100));
  expect_refused(load_policy, dir / kPolicyFile);
  write_bytes(dir / kPolicyFile, policy);
  EXPECT_NO_THROW(LearnedPolicy::load(dir));

  damage_middle(dir / kCheckpointFile);
  expect_refused(resume, dir / kCheckpointFile);
  write_bytes(dir / kCheckpointFile, checkpoint.substr(0, checkpoint.size() * 3 / 4));
  expect_refused(resume, dir / kCheckpointFile);
  write_bytes(dir / kCheckpointFile, checkpoint);
  EXPECT_EQ(resume_run(dir, TrainOptions{std::nullopt, 6, true}).episodes, 6);
}

// Files written by LibTorch's own writer (every earlier auvtrack version) carry the same zip
// CRC-32s: intact, they are read; damaged, refused.
TEST(TrainingRunTest, FilesOfLibTorchsOwnWriterAreVerifiedToo) {
  const fs::path dir = fresh_dir("plain_writer");
  fs::create_directories(dir);
  const fs::path file = dir / "plain.pt";
  CheckpointHeader header{"policy", "masac", "name = \"x\"\n", 2, 24, 1, {16, 16}, true};
  torch::serialize::OutputArchive out;
  write_header(out, header);
  out.write("actor/weight", torch::randn({64, 64}));
  out.save_to(file.string());
  EXPECT_EQ(read_checkpoint_header(file).hidden_sizes, header.hidden_sizes);
  damage_middle(file);
  EXPECT_THROW(read_checkpoint_header(file), std::runtime_error);
}

// The stop names the update and the env step, and says whether a checkpoint is there to
// resume: with one after every episode there is (episode 1 ends before the first update at
// decision 30 off-policy, 40 on-policy); with one every 100 episodes there is none.
TEST(TrainingRunTest, NonFiniteLossStopsSayingWhetherACheckpointIsKept) {
  for (Algorithm algorithm : {Algorithm::kMasac, Algorithm::kMappo}) {
    for (int checkpoint_every : {1, 100}) {
      const fs::path dir =
          fresh_dir(fmt::format("nan_{}_{}", algorithm_name(algorithm), checkpoint_every));
      RunConfig run = tiny_run(algorithm);
      // inf as a float reward, so the losses become non-finite. The file loaders refuse such a
      // weight; a scenario built in code reaches the trainer unchecked, and its guard must hold.
      run.scenario.reward.weight_approach = 1e300;
      run.train.checkpoint_every = checkpoint_every;
      run.train.rollout_steps = 40;
      try {
        train_new_run(run, dir, quiet());
        ADD_FAILURE() << "training went on with a non-finite loss";
      } catch (const std::runtime_error& e) {
        EXPECT_THAT(e.what(), HasSubstr("at update 1 ("));
        EXPECT_THAT(e.what(),
                    HasSubstr(algorithm == Algorithm::kMappo ? "(1 PPO update cycles, env step 40)"
                                                             : "(env step 30)"));
        if (checkpoint_every == 1) {
          EXPECT_THAT(e.what(), HasSubstr(fmt::format("The last good checkpoint '{}' (after "
                                                      "episode 1) is kept",
                                                      (dir / kCheckpointFile).string())));
        } else {
          EXPECT_THAT(e.what(), HasSubstr("No checkpoint was written yet (the first comes after "
                                          "episode 100), so '" +
                                          dir.string() + "' cannot be resumed"));
        }
      }
      if (checkpoint_every == 1) {
        EXPECT_EQ(read_run_progress(dir).episodes, 1);
        EXPECT_TRUE(fs::exists(dir / kPolicyFile));
      } else {
        EXPECT_FALSE(fs::exists(dir / kCheckpointFile));
        EXPECT_THROW(resume_run(dir, quiet()), std::runtime_error);
      }
    }
  }
}

TEST(TrainingRunTest, ResumeRefusesAMissingOrForeignMetricsFile) {
  const fs::path dir = fresh_dir("metrics");
  train_new_run(tiny_run(), dir, TrainOptions{std::nullopt, 2, true});
  const std::string metrics = read_bytes(dir / kMetricsFile);
  const std::string config = read_bytes(dir / kConfigFile);
  const auto expect_refused = [&](const std::string& needle) {
    try {
      resume_run(dir, TrainOptions{std::nullopt, 4, true});
      ADD_FAILURE() << "resumed without its metrics (" << needle << ")";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr((dir / kMetricsFile).string()));
      EXPECT_THAT(e.what(), HasSubstr(needle));
    }
    EXPECT_EQ(read_bytes(dir / kConfigFile), config);
  };
  fs::remove(dir / kMetricsFile);
  expect_refused("is missing");
  EXPECT_FALSE(fs::exists(dir / kMetricsFile));
  write_bytes(dir / kMetricsFile, "a,b,c\n1,2,3\n");
  expect_refused("does not start with the metrics header");
  write_bytes(dir / kMetricsFile, metrics.substr(0, metrics.find('\n') + 1));
  expect_refused("holds 0 episode rows but the checkpoint covers 2");
  write_bytes(dir / kMetricsFile, metrics);
  EXPECT_EQ(resume_run(dir, TrainOptions{std::nullopt, 4, true}).episodes, 4);
  EXPECT_EQ(csv_rows(dir / kMetricsFile).size(), 5u);
}

TEST(TrainingRunTest, ResumeRefusesALimitTheRunHasReached) {
  const fs::path dir = fresh_dir("limit");
  train_new_run(tiny_run(), dir, TrainOptions{40, std::nullopt, true});
  const std::string config = read_bytes(dir / kConfigFile);
  const std::string metrics = read_bytes(dir / kMetricsFile);
  for (const TrainOptions& options :
       {TrainOptions{30, std::nullopt, true}, TrainOptions{40, std::nullopt, true},
        TrainOptions{std::nullopt, 1, true}}) {
    try {
      resume_run(dir, options);
      ADD_FAILURE() << "resumed a run past its new limit";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(fmt::format("the run in '{}' has already trained 40 env "
                                                  "steps (1 episodes)",
                                                  dir.string())));
      EXPECT_THAT(e.what(), HasSubstr(options.overrides.count("total_steps") ? "--total-steps"
                                                                             : "--episodes"));
    }
    EXPECT_EQ(read_bytes(dir / kConfigFile), config);
    EXPECT_EQ(read_bytes(dir / kMetricsFile), metrics);
  }
}

// A stop between episodes: the steps trained are the checkpoint's, past the last row's.
TEST(TrainingRunTest, ProgressIsTheStepsTrainedNotTheLastRows) {
  const fs::path dir = fresh_dir("progress");
  train_new_run(tiny_run(), dir, TrainOptions{40, std::nullopt, true});
  const auto rows = csv_rows(dir / kMetricsFile);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][1], "25");
  const RunProgress progress = read_run_progress(dir);
  EXPECT_EQ(progress.env_steps, 40);
  EXPECT_EQ(progress.episodes, 1);
  EXPECT_GT(progress.updates, 0);
  EXPECT_THROW(read_run_progress(fresh_dir("none")), std::runtime_error);
}

TEST(CheckpointHeaderTest, ReadsAFileAndItsBytes) {
  const fs::path dir = fresh_dir("header");
  train_new_run(tiny_run(), dir, quiet());
  const CheckpointHeader from_file = read_checkpoint_header(dir / kPolicyFile);
  EXPECT_EQ(from_file.kind, "policy");
  EXPECT_EQ(from_file.algorithm, "masac");
  EXPECT_EQ(from_file.num_agents, 2);
  const std::string bytes = read_bytes(dir / kCheckpointFile);
  const CheckpointHeader from_bytes = read_checkpoint_header(
      std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), "buffer");
  EXPECT_EQ(from_bytes.kind, "training");
  EXPECT_EQ(from_bytes.hidden_sizes, (std::vector<std::int64_t>{16, 16}));
}

// Whatever the bytes, a header or a std::runtime_error naming the input: never a crash.
TEST(CheckpointHeaderTest, AnyBytesGiveAHeaderOrAClearError) {
  const fs::path dir = fresh_dir("fuzz");
  train_new_run(tiny_run(), dir, TrainOptions{std::nullopt, 2, true});
  const std::string policy = read_bytes(dir / kPolicyFile);
  const auto read = [](const std::string& bytes) {
    return read_checkpoint_header(
        std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), "input");
  };
  int refused = 0, read_ok = 0;
  const auto attempt = [&](const std::string& bytes) {
    try {
      read(bytes);
      ++read_ok;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr("'input'"));
      ++refused;
    }
  };
  attempt("");
  attempt("PK\x05\x06");
  attempt(std::string(22, '\0'));
  for (std::size_t n = 0; n < policy.size(); n += 97) attempt(policy.substr(0, n));
  std::mt19937 random(7);
  for (int k = 0; k < 300; ++k) {
    std::string bytes = policy;
    const std::size_t at = random() % bytes.size();
    bytes[at] = static_cast<char>(random());
    attempt(bytes);
  }
  for (int k = 0; k < 50; ++k) {
    std::string bytes(random() % 4096, '\0');
    for (char& c : bytes) c = static_cast<char>(random());
    attempt(bytes);
  }
  EXPECT_GT(refused, 100);
  EXPECT_EQ(read(policy).kind, "policy");
  (void)read_ok;
}

TEST(ZipIntegrityTest, Crc32OfTheStandardCheckString) {
  const std::string check = "123456789";
  EXPECT_EQ(
      crc32_update(0, std::span(reinterpret_cast<const std::uint8_t*>(check.data()), check.size())),
      0xCBF43926u);
}

}  // namespace
}  // namespace auvtrack::rl
