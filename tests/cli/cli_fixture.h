// The fixture of the end-to-end CLI tests: a scratch folder per test, the real binary run
// through the shell with stdout/stderr captured, and small file helpers.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "testing/shell.h"

namespace vergence::testing {

// A CSV as columns of strings by header name (a field missing at the end of a row: empty).
inline std::map<std::string, std::vector<std::string>> CsvColumns(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ',');) names.push_back(f);
  std::map<std::string, std::vector<std::string>> cols;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string f;
    for (size_t k = 0; k < names.size(); ++k) {
      if (!std::getline(ls, f, ',')) f.clear();
      cols[names[k]].push_back(f);
    }
  }
  return cols;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The process id keeps two suites run at once (a sanitized and a normal build, two
    // checkouts) out of each other's folders.
    dir_ = fs::temp_directory_path() / ("vergence_" + std::string(info->test_suite_name()) + "_" +
                                        info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `vergence ARGS` (ARGS as typed in a shell); exit code, stdout and stderr.
  Result Run(const std::string& args) {
    return Shell(std::string(VERGENCE_BINARY) + " " + args, dir_);
  }

  std::string Write(const std::string& name, const std::string& content) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << content;
    return p.string();
  }

  // Regular files in the scratch folder (inputs written by the test included).
  int CountFiles() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) n += e.is_regular_file();
    return n;
  }

  std::string Src(const std::string& rel) const {
    return std::string(VERGENCE_SOURCE_DIR) + "/" + rel;
  }
  std::string Rig() const { return Src("data/rigs/paper.json"); }
  std::string Out(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

}  // namespace vergence::testing
