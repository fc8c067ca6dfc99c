#include "common/farm/spool.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/base/atomic_file.h"

namespace shoal::farm {
namespace {
namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const std::string d = testing::TempDir() + "/spool-" + name + "-" + std::to_string(getpid());
  fs::remove_all(d);
  return d;
}

memory::MemoryFile SomePairs(size_t n) {
  memory::MemoryFile m;
  m.header.robot = 5;
  for (size_t i = 0; i < n; ++i)
    m.pairs.push_back({.left = 0.1, .intensity = 0.1, .right = 0.1, .tick = i, .time = 0.02 * static_cast<double>(i)});
  return m;
}

TEST(Spool, KeepsMemoriesAndJobsAcrossARestart) {
  const std::string dir = TempDir("restart");
  Job job{.request_id = 77, .robot_id = 5, .memory_id = 3, .learner = "reactive", .parameters = "threshold=0.01",
          .seed = 9, .version = 4, .base_version = 3, .effective_tick = 1200};
  {
    Spool s(dir);
    s.SaveMemory(5, 3, SomePairs(10));
    s.SaveJob(job);
  }
  Spool again(dir);
  EXPECT_TRUE(again.HasMemory(5, 3));
  EXPECT_FALSE(again.HasMemory(5, 4));
  EXPECT_EQ(again.LoadMemory(5, 3).pairs.size(), 10u);
  std::vector<std::string> errors;
  const auto jobs = again.LoadJobs(&errors);
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0], job);
  EXPECT_TRUE(errors.empty());
  job.state = Job::State::kDone;
  again.SaveJob(job);
  EXPECT_EQ(again.LoadJob(77)->state, Job::State::kDone);
}

TEST(Spool, RefusesAMemoryLargerThanItsLimit) {
  Spool s(TempDir("big"), {.max_pairs = 100});
  try {
    s.SaveMemory(5, 1, SomePairs(101));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("101 pairs, more than the farm accepts (100)"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(s.HasMemory(5, 1));  // nothing half-written
}

TEST(Spool, ACorruptOrOverclaimingMemoryFileIsOneLine) {
  Spool s(TempDir("corrupt"));
  s.SaveMemory(5, 1, SomePairs(10));
  std::string bytes = ReadFile(s.MemoryPath(5, 1));
  bytes[bytes.size() - 3] ^= 0x5a;
  WriteFileAtomic(s.MemoryPath(5, 1), bytes);
  EXPECT_THROW(
      {
        try {
          s.LoadMemory(5, 1);
        } catch (const memory::MemoryFileError& e) {
          EXPECT_NE(std::string(e.what()).find("checksum mismatch"), std::string::npos) << e.what();
          throw;
        }
      },
      memory::MemoryFileError);
  // A header that claims 2^40 payload bytes is refused without reading them.
  bytes = ReadFile(s.MemoryPath(5, 1));
  const uint64_t claim = 1ull << 40;
  for (int i = 0; i < 8; ++i) bytes[12 + i] = static_cast<char>((claim >> (8 * i)) & 0xff);
  WriteFileAtomic(s.MemoryPath(5, 2), bytes);
  try {
    s.LoadMemory(5, 2);
    FAIL();
  } catch (const memory::MemoryFileError& e) {
    EXPECT_NE(std::string(e.what()).find("header says 1099511627776 payload bytes"), std::string::npos) << e.what();
  }
  try {
    s.LoadMemory(6, 1);
    FAIL();
  } catch (const memory::MemoryFileError& e) {
    EXPECT_NE(std::string(e.what()).find("no such memory in the spool"), std::string::npos) << e.what();
  }
}

TEST(Spool, AFileTooBigIsRefusedBeforeItIsRead) {
  Spool s(TempDir("huge"), {.max_file_bytes = 1000});
  s.SaveMemory(5, 1, SomePairs(200));
  try {
    s.LoadMemory(5, 1);
    FAIL();
  } catch (const memory::MemoryFileError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the farm reads (1000)"), std::string::npos) << e.what();
  }
}

TEST(Spool, ABadJobFileIsSetAsideAndTheRestServed) {
  const std::string dir = TempDir("badjob");
  Spool s(dir);
  s.SaveJob({.request_id = 1, .robot_id = 2, .learner = "reactive"});
  s.SaveJob({.request_id = 2, .robot_id = 2, .learner = "reactive"});
  { std::ofstream(dir + "/jobs/3.job") << "request_id: 3 robot_id: \"two\""; }
  std::vector<std::string> errors;
  const auto jobs = s.LoadJobs(&errors);
  EXPECT_EQ(jobs.size(), 2u);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("3.job: not a job file"), std::string::npos) << errors[0];
  EXPECT_TRUE(fs::exists(dir + "/jobs/bad/3.job"));
  EXPECT_FALSE(fs::exists(dir + "/jobs/3.job"));
}

TEST(Spool, KeepsTheRobotsProbationResultsByVersion) {
  const std::string dir = TempDir("results");
  Spool s(dir);
  const ProbationResult kept{.robot_id = 5, .version = 4, .tick = 9322, .kept = true, .level = 0.1 / 3, .baseline = 0.02};
  const ProbationResult rolled{.robot_id = 5, .version = 2, .tick = 8572, .kept = false, .level = 0.0198, .baseline = 0.095};
  s.SaveResult(kept);
  s.SaveResult(rolled);
  s.SaveResult({.robot_id = 6, .version = 3});
  EXPECT_TRUE(s.HasResult(5, 4));
  EXPECT_FALSE(s.HasResult(5, 3));
  { std::ofstream(dir + "/results/5-v9.txt") << "robot 5 version nine"; }
  { std::ofstream(dir + "/results/5-v7.txt") << "robot 5 version 8 tick 1 kept 1 level 0.1 baseline 0.1\n"; }
  std::vector<std::string> errors;
  const auto results = Spool(dir).LoadResults(5, &errors);  // a restarted worker reads them back
  EXPECT_EQ(results, (std::vector<ProbationResult>{rolled, kept}));  // by version, every bit kept
  ASSERT_EQ(errors.size(), 2u);  // one that does not parse, one whose name says another version
  for (const std::string& e : errors) EXPECT_NE(e.find(": not a probation result"), std::string::npos) << e;
}

TEST(Spool, AnUnwritableFolderIsOneLine) {
  EXPECT_THROW(Spool("/proc/shoal-spool"), std::runtime_error);
}

}  // namespace
}  // namespace shoal::farm
