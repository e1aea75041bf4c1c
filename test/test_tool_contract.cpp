/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The tools do what they say and what was asked: a closed stdout (`| head`) costs no output
 * and leaves no temporary file, options that cannot apply are refused instead of quietly
 * doing something else, and the dimension is decided with a tolerance relative to the
 * cloud's extent.
 */
#include "bad_input.h"

#include <sys/types.h>

namespace {

/** Runs \a tool with \a args, its stdout a pipe whose reading end is already closed (as after
 * `| head -1`: every write to stdout fails), stderr to /dev/null; returns the wait status. */
int
runWithClosedStdout(const std::string& tool, const std::vector<std::string>& args)
{
  int fds[2];
  if (::pipe(fds) != 0)
    return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ::dup2(fds[1], 1);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 2);
    std::vector<char*> argv{const_cast<char*>(tool.c_str())};
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(tool.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fds[0]);
  ::close(fds[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

std::string
describe(int status)
{
  if (WIFSIGNALED(status))
    return "killed by signal " + std::to_string(WTERMSIG(status));
  return "exit " + std::to_string(WEXITSTATUS(status));
}

} // namespace

TEST_F(BadInput, AClosedStdoutCostsNoOutput)
{
  const std::string out = path("out.pcd"), guards = path("g.pcd"), json = path("s.json");
  const int status = runWithClosedStdout(kDecomp, {kComb, out, "-guards", guards, "-json", json});
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << describe(status);
  pcl::PointCloud<pcl::PointXYZLNormal> labelled;
  ASSERT_EQ(pcl::io::loadPCDFile(out, labelled), 0);
  EXPECT_EQ(labelled.size(), 8000u);
  EXPECT_NE(slurpFile(json).find("\"guards\""), std::string::npos);
  const std::string visible = path("v.pcd");
  const int v = runWithClosedStdout(PCL_ASTAR_VISIBLE_TOOL, {kComb, visible, "-vp", "0,0,0"});
  ASSERT_TRUE(WIFEXITED(v) && WEXITSTATUS(v) == 0) << describe(v);
  expectOnlyFiles({"out.pcd", "g.pcd", "s.json", "v.pcd"});
}
