#include "common/base/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

namespace shoal {
namespace {

TEST(AtomicFileTest, WritesAndReplaces) {
  const auto dir = std::filesystem::temp_directory_path() / ("shoal_af_" + std::to_string(::getpid()));
  const std::string path = (dir / "sub" / "x.txt").string();
  WriteFileAtomic(path, "one");
  EXPECT_EQ(ReadFile(path), "one");
  WriteFileAtomic(path, "two");
  EXPECT_EQ(ReadFile(path), "two");
  // No temporary files left beside the target.
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "sub")) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFileTest, FailureKeepsOldFileAndNamesPath) {
  // A target that is a directory cannot be replaced by rename.
  const auto dir = std::filesystem::temp_directory_path() / ("shoal_af2_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "target");
  try {
    WriteFileAtomic((dir / "target").string(), "x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("target"), std::string::npos);
  }
  EXPECT_TRUE(std::filesystem::is_directory(dir / "target"));
  std::filesystem::remove_all(dir);
}

TEST(AtomicFileTest, ReadMissingNamesPath) {
  try {
    ReadFile("/nonexistent/shoal/file");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/shoal/file"), std::string::npos);
  }
}

}  // namespace
}  // namespace shoal
