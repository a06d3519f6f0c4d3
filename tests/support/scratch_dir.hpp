// A test fixture with a scratch directory of its own, named after the test (so tests that run
// at once never share one): created empty before each test, removed after. Thread-safety: one
// fixture per test.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace qsphere::test {

/// What a command run by a test returned: its exit code (-1: killed by a signal), stdout, stderr.
struct Outcome {
  int code;
  std::string out, err;
};

/// Refused as bad input: exit 2 and `message` on stderr.
inline void expect_refused(const Outcome& r, const std::string& message) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
}

class ScratchDirTest : public ::testing::Test {
 protected:
  /// `prefix` names the suite: the directory is TMP/<prefix><test name>.
  explicit ScratchDirTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace qsphere::test
