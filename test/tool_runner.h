/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Running the command-line tools from tests: exit code and output, and a per-test folder that
 * must hold no stray file at the end.
 */
#pragma once

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <png.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <string>
#include <unistd.h>



namespace pcl_astar_test {

namespace fs = std::filesystem;

struct RunResult {
  int code;
  std::string output; // stdout and stderr
};

inline RunResult
runTool(const std::string& tool, const std::string& args)
{
  // Unique per process and call: ctest runs several test processes at once.
  static int calls = 0;
  const fs::path log = fs::temp_directory_path() / ("pcl_astar_tool_" + std::to_string(::getpid()) +
                                                    "_" + std::to_string(++calls) + ".log");
  const std::string cmd = "'" + tool + "' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

/** \a r's output holds \a text. */
inline void
expectSays(const RunResult& r, const std::string& text)
{
  EXPECT_NE(r.output.find(text), std::string::npos) << "expected: " << text << "\ngot: " << r.output;
}

/** \a r's output holds each of \a texts. */
inline void
expectSays(const RunResult& r, std::initializer_list<std::string> texts)
{
  for (const auto& t : texts)
    expectSays(r, t);
}

/** \a r's output does not hold \a text. */
inline void
expectNotSaid(const RunResult& r, const std::string& text)
{
  EXPECT_EQ(r.output.find(text), std::string::npos) << "not expected: " << text << "\ngot: " << r.output;
}

/** \a r failed (any non-zero exit status) and said \a message. */
inline void
expectFailed(const RunResult& r, const std::string& message)
{
  EXPECT_NE(r.code, 0) << r.output;
  expectSays(r, message);
}

/** \a r exited with status 1, the tools' own refusal (not a crash or a usage error), and said
 * \a message. */
inline void
expectError(const RunResult& r, const std::string& message)
{
  EXPECT_EQ(r.code, 1) << r.output;
  expectSays(r, message);
}

class ToolTest : public ::testing::Test {
protected:
  void
  SetUp() override
  {
    // The process id keeps two runs of the suite at once (two build folders, or a CI clone
    // beside a working copy) out of each other's files: SetUp empties the folder.
    dir_ = fs::temp_directory_path() /
           ("pcl_astar_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void
  TearDown() override
  {
    fs::remove_all(dir_);
  }
  std::string
  path(const std::string& name) const
  {
    return (dir_ / name).string();
  }
  /** No file other than the inputs may be left in the folder (no partial or temporary output). */
  void
  expectOnlyFiles(std::initializer_list<std::string> names) const
  {
    std::size_t count = 0;
    for (const auto& e : fs::directory_iterator(dir_)) {
      ++count;
      bool expected = false;
      for (const auto& n : names)
        expected = expected || e.path().filename() == n;
      EXPECT_TRUE(expected) << "unexpected file left behind: " << e.path();
    }
    EXPECT_EQ(count, names.size());
  }
  fs::path dir_;
};

} // namespace pcl_astar_test
