/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The tools' outputs, all checked before any work and committed together: no output may be an
 * input or another output (by path, through symlinks, "./", or a hard link), none may be a
 * directory or a special file, each is written to a uniquely named temporary file next to its
 * target, and the temporary files are removed on failure and on every signal that ends the
 * process and can be caught (SIGPIPE is ignored: a closed stdout costs no output).
 */
#pragma once

#include "tool_common.h"

#include <pcl/console/print.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

namespace pcl_astar {
namespace tools {

namespace detail {

/** Temporary files the signal handler removes: fixed storage, no allocation in the handler. */
struct TempRegistry {
  static constexpr int kMax = 16;
  static constexpr int kPathMax = 4096;
  char paths[kMax][kPathMax];
  volatile std::sig_atomic_t used[kMax];
};

inline TempRegistry&
tempRegistry()
{
  static TempRegistry r{};
  return r;
}

/** The signals whose default action ends the process and that a process can catch: each one
 * removes the temporaries first. SIGPIPE is not among them: it is ignored (a closed stdout,
 * as in `| head`, must not cost the outputs; writes to it then fail, and are not checked). */
constexpr int kAsyncSignals[] = {SIGHUP,  SIGINT,  SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM,
                                 SIGTERM, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF, SIGIO,
                                 SIGPWR,  SIGSTKFLT};
/** Faults: the temporaries are removed, then the handler that was there before (a sanitizer's
 * report, or the core dump) takes the signal. They cannot be held back. */
constexpr int kFaultSignals[] = {SIGILL, SIGTRAP, SIGABRT, SIGBUS, SIGFPE, SIGSEGV, SIGSYS};

/** The actions in place before installSignalCleanup(), restored before a signal is raised
 * again. */
inline struct sigaction*
previousActions()
{
  static struct sigaction previous[NSIG];
  return previous;
}

/** Calls \a f with every signal the cleanup handles: kAsyncSignals, the real-time signals
 * (their default ends the process) and, with \a faults, kFaultSignals. */
template <typename F>
void
forEachCleanupSignal(bool faults, F&& f)
{
  for (const int sig : kAsyncSignals)
    f(sig);
  for (int sig = SIGRTMIN; sig <= SIGRTMAX; ++sig)
    f(sig);
  if (faults)
    for (const int sig : kFaultSignals)
      f(sig);
}

extern "C" inline void
removeTempsAndReraise(int sig)
{
  auto& r = tempRegistry();
  for (int i = 0; i < TempRegistry::kMax; ++i)
    if (r.used[i])
      ::unlink(r.paths[i]);
  // The signal is blocked while this runs: raised now, it reaches the restored action as soon
  // as this returns (a fault repeats on return as well).
  sigaction(sig, &previousActions()[sig], nullptr);
  std::raise(sig);
}

inline void
installSignalCleanup()
{
  static bool installed = false;
  if (installed)
    return;
  installed = true;
  std::signal(SIGPIPE, SIG_IGN);
  forEachCleanupSignal(true, [](int sig) {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = removeTempsAndReraise;
    sigemptyset(&sa.sa_mask);
    if (sigaction(sig, nullptr, &previousActions()[sig]) != 0 ||
        previousActions()[sig].sa_handler == SIG_IGN) // ignored by the caller (nohup): stays so
      return;
    sigaction(sig, &sa, nullptr);
  });
}

inline int
registerTemp(const std::string& path)
{
  auto& r = tempRegistry();
  if (path.size() + 1 > static_cast<std::size_t>(TempRegistry::kPathMax))
    return -1;
  for (int i = 0; i < TempRegistry::kMax; ++i)
    if (!r.used[i]) {
      std::memcpy(r.paths[i], path.c_str(), path.size() + 1);
      r.used[i] = 1;
      return i;
    }
  return -1;
}

inline void
unregisterTemp(int slot)
{
  if (slot >= 0)
    tempRegistry().used[slot] = 0;
}

} // namespace detail

/** The first call of a tool's main(): SIGPIPE ignored and the cleanup signals handled before
 * anything is printed, and stdout line-buffered, so that its messages stay in order with
 * stderr's also in a file or a pipe. */
inline void
startTool()
{
  detail::installSignalCleanup();
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
}

/** A tool's first steps: startTool(), the help (helpExitCode), then its options parsed by \a
 * parse into \a o. Returns -1 when the tool goes on, else its exit code (1: bad options, the
 * reason printed). */
template <typename Options>
int
startAndParse(int argc, char** argv, void (*help)(const char*),
              bool (*parse)(int, char**, Options&), Options& o)
{
  startTool();
  if (const int code = helpExitCode(argc, argv, help); code >= 0)
    return code;
  return parse(argc, argv, o) ? -1 : 1;
}

/** True when \a a and \a b name the same file: the same inode when both exist (hard links,
 * symlinks), else the same path once "." , ".." and symlinked folders are resolved. */
inline bool
samePath(const std::string& a, const std::string& b)
{
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0)
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  std::error_code ea, eb;
  const auto ca = std::filesystem::weakly_canonical(std::filesystem::absolute(a), ea);
  const auto cb = std::filesystem::weakly_canonical(std::filesystem::absolute(b), eb);
  if (ea || eb)
    return std::filesystem::absolute(a).lexically_normal() ==
           std::filesystem::absolute(b).lexically_normal();
  return ca == cb;
}

/** The set of files a tool writes. Add every output (with the option that names it), check
 * them against the inputs, then write each to tempPath() and commit all at the end. Whatever
 * was not committed is removed when the set is destroyed or the process gets a signal. */
class OutputSet {
public:
  OutputSet() { detail::installSignalCleanup(); }
  ~OutputSet()
  {
    for (auto& o : outputs_)
      if (!o.committed && !o.temp.empty()) {
        std::remove(o.temp.c_str());
        detail::unregisterTemp(o.slot);
      }
  }
  OutputSet(const OutputSet&) = delete;
  OutputSet&
  operator=(const OutputSet&) = delete;

  /** Register an output; returns its index. \a role names it in messages ("the output",
   * "-guards"). Nothing is created yet. */
  std::size_t
  add(const std::string& role, const std::string& target)
  {
    outputs_.push_back({role, target, "", -1, false});
    return outputs_.size() - 1;
  }

  /** Refuses (with a message) an output named "-", equal to an input or to another output, a directory
   * or special file as target, or a folder that takes no file; then creates each temporary
   * file. Call before any work. */
  bool
  prepare(const std::vector<std::string>& inputs)
  {
    for (std::size_t i = 0; i < outputs_.size(); ++i) {
      const auto& o = outputs_[i];
      if (o.target == "-") { // (it would create a file named "-")
        pcl::console::print_error("%s cannot be '-': the tools write their outputs to files "
                                  "(stdout carries the messages). Give a file name.\n",
                                  o.role.c_str());
        return false;
      }
      for (const auto& in : inputs)
        if (samePath(o.target, in)) {
          pcl::console::print_error("Refusing to write %s %s: it is the input file %s, which "
                                    "would be overwritten. Choose another output path.\n",
                                    o.role.c_str(), o.target.c_str(), in.c_str());
          return false;
        }
      for (std::size_t j = 0; j < i; ++j)
        if (samePath(o.target, outputs_[j].target)) {
          pcl::console::print_error("%s and %s both name %s: give each output its own path.\n",
                                    outputs_[j].role.c_str(), o.role.c_str(),
                                    o.target.c_str());
          return false;
        }
      if (!checkTarget(o))
        return false;
    }
    const mode_t mask = ::umask(0); // (read it back: the tools are single-threaded here)
    ::umask(mask);
    for (auto& o : outputs_) {
      struct stat existing;
      o.mode = ::stat(o.target.c_str(), &existing) == 0 && S_ISREG(existing.st_mode)
                   ? (existing.st_mode & 07777)
                   : (0666 & ~mask);
      std::string pattern = o.target + ".tmpXXXXXX";
      std::vector<char> buf(pattern.begin(), pattern.end());
      buf.push_back('\0');
      // A signal between creating the file and registering it would leave it behind: the
      // cleanup signals wait until it is registered (found by ASignalLeavesNoTemporaryFile).
      const SignalBlock hold;
      const int fd = ::mkstemp(buf.data());
      const int mkstemp_errno = errno;
      if (fd >= 0) {
        // mkstemp makes the file private (0600); the finished output gets the mode of the file
        // it replaces, or that of any new file (0666 less the umask).
        ::fchmod(fd, o.mode);
        ::close(fd);
        o.temp = buf.data();
        o.slot = detail::registerTemp(o.temp);
      }
      if (fd < 0) {
        pcl::console::print_error("Cannot write output %s (%s): folder missing or not "
                                  "writable (%s).\n",
                                  o.target.c_str(), o.role.c_str(),
                                  std::strerror(mkstemp_errno));
        return false;
      }
    }
    return true;
  }

  const std::string&
  tempPath(std::size_t i) const
  {
    return outputs_[i].temp;
  }
  const std::string&
  target(std::size_t i) const
  {
    return outputs_[i].target;
  }

  /** Moves every finished file into place. The targets are checked again first, so that a
   * target that became a directory meanwhile fails the whole set rather than half of it. */
  bool
  commitAll()
  {
    for (const auto& o : outputs_)
      if (!checkTarget(o))
        return false;
    // A signal now waits until every output is in place: all of them, or (on a failed rename)
    // the ones before it, never a signal-torn set.
    const SignalBlock hold;
    for (auto& o : outputs_) {
      if (std::rename(o.temp.c_str(), o.target.c_str()) != 0) {
        pcl::console::print_error("Cannot move the finished %s into place at %s: %s.\n",
                                  o.role.c_str(), o.target.c_str(), std::strerror(errno));
        return false;
      }
      o.committed = true;
      detail::unregisterTemp(o.slot);
    }
    return true;
  }

private:
  /** The cleanup's asynchronous signals held back while alive (delivered when it ends). */
  struct SignalBlock {
    SignalBlock()
    {
      sigset_t block;
      sigemptyset(&block);
      detail::forEachCleanupSignal(false, [&block](int sig) { sigaddset(&block, sig); });
      sigprocmask(SIG_BLOCK, &block, &previous);
    }
    ~SignalBlock() { sigprocmask(SIG_SETMASK, &previous, nullptr); }
    SignalBlock(const SignalBlock&) = delete;
    SignalBlock&
    operator=(const SignalBlock&) = delete;
    sigset_t previous;
  };

  struct Output {
    std::string role, target, temp;
    int slot;
    bool committed;
    mode_t mode = 0644; ///< the finished file's permissions
  };

  static bool
  checkTarget(const Output& o)
  {
    struct stat st;
    if (::stat(o.target.c_str(), &st) == 0) {
      if (S_ISDIR(st.st_mode)) {
        pcl::console::print_error("Cannot write %s %s: it is a directory.\n", o.role.c_str(),
                                  o.target.c_str());
        return false;
      }
      if (!S_ISREG(st.st_mode)) {
        pcl::console::print_error("Cannot write %s %s: it exists and is not a regular file.\n",
                                  o.role.c_str(), o.target.c_str());
        return false;
      }
    }
    return true;
  }

  std::vector<Output> outputs_;
};

} // namespace tools
} // namespace pcl_astar
