#include "vergence/util/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

#include "vergence/util/error.h"

namespace vergence {
namespace {

namespace fs = std::filesystem;

// A fresh, empty folder per test.
fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("vergence_atomic_file_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(WriteFileAtomic, WritesTheContentAndNothingElse) {
  const fs::path dir = FreshDir("writes");
  const std::string content("line 1\nline 2\0binary\n", 21);
  WriteFileAtomic((dir / "a.txt").string(), content);
  EXPECT_EQ(ReadFile((dir / "a.txt").string()), content);
  EXPECT_EQ(Entries(dir), std::vector<std::string>{"a.txt"});  // no temporary left behind
  const std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', 0, 255};
  WriteFileAtomic((dir / "b.png").string(), png);
  const std::string back = ReadFile((dir / "b.png").string());
  EXPECT_EQ(std::vector<uint8_t>(back.begin(), back.end()), png);
  fs::remove_all(dir);
}

TEST(WriteFileAtomic, OverwritesAnExistingFile) {
  const fs::path dir = FreshDir("overwrites");
  const std::string path = (dir / "a.txt").string();
  WriteFileAtomic(path, "a much longer first version\n");
  WriteFileAtomic(path, "short\n");
  EXPECT_EQ(ReadFile(path), "short\n");
  WriteFileDurable(path, "durable\n");
  EXPECT_EQ(ReadFile(path), "durable\n");
  WriteFileAtomic(path, "");
  EXPECT_EQ(ReadFile(path), "");
  EXPECT_EQ(Entries(dir), std::vector<std::string>{"a.txt"});
  fs::remove_all(dir);
}

TEST(WriteFileAtomic, DurableWritesTheSameBytes) {
  const fs::path dir = FreshDir("durable");
  std::string big(1 << 20, 'x');
  for (size_t i = 0; i < big.size(); i += 7) big[i] = static_cast<char>(i % 251);
  WriteFileDurable((dir / "big.bin").string(), big);
  EXPECT_EQ(ReadFile((dir / "big.bin").string()), big);
  WriteFileAtomic((dir / "big2.bin").string(), big, Durability::kDurable);
  EXPECT_EQ(ReadFile((dir / "big2.bin").string()), big);
  EXPECT_EQ(Entries(dir), (std::vector<std::string>{"big.bin", "big2.bin"}));
  fs::remove_all(dir);
}

TEST(WriteFileAtomic, MissingFolderIsAnInputErrorAndCreatesNothing) {
  const fs::path dir = FreshDir("missing");
  for (const Durability d : {Durability::kAtomic, Durability::kDurable}) {
    try {
      WriteFileAtomic((dir / "nope" / "b.txt").string(), "x", d);
      FAIL() << "no exception";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(Entries(dir).empty());
  fs::remove_all(dir);
}

TEST(WriteFileAtomic, FailedCommitLeavesNoPartialFile) {
  // The destination is a folder: the temporary file is written, the rename fails, and
  // neither a temporary nor a partial destination may remain.
  const fs::path dir = FreshDir("commit");
  fs::create_directories(dir / "target" / "inside");
  for (const Durability d : {Durability::kAtomic, Durability::kDurable}) {
    EXPECT_THROW(WriteFileAtomic((dir / "target").string(), "content", d), InputError);
    EXPECT_EQ(Entries(dir), std::vector<std::string>{"target"});
    EXPECT_TRUE(fs::is_directory(dir / "target" / "inside"));
  }
  fs::remove_all(dir);
}

TEST(WriteFileAtomic, FailedWriteLeavesThePreviousFileAndNoPartialOne) {
  // A file size limit makes write() fail part-way (EFBIG after the first 4096 bytes): the
  // destination must keep its previous content and no temporary may remain.
  const fs::path dir = FreshDir("partial");
  const std::string path = (dir / "a.txt").string();
  WriteFileAtomic(path, "old\n");
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string big(100000, 'n');
  for (const Durability d : {Durability::kAtomic, Durability::kDurable}) {
    try {
      WriteFileAtomic(path, big, d);
      ADD_FAILURE() << "no exception";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("write failed"), std::string::npos) << e.what();
    }
  }
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(ReadFile(path), "old\n");
  EXPECT_EQ(Entries(dir), std::vector<std::string>{"a.txt"});
  fs::remove_all(dir);
}

TEST(TemporaryPathFor, IsInTheSameFolderAndUnique) {
  const std::string a = TemporaryPathFor("/some/folder/out.json");
  const std::string b = TemporaryPathFor("/some/folder/out.json");
  EXPECT_NE(a, b);
  EXPECT_EQ(fs::path(a).parent_path(), fs::path("/some/folder"));
  EXPECT_EQ(fs::path(a).filename().string().rfind(".out.json.tmp.", 0), 0u) << a;
}

}  // namespace
}  // namespace vergence
