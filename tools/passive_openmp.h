/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * OpenMP's idle threads wait passively in the tools unless the user says otherwise.
 *
 * libgomp's threads spin for a while after each parallel region (OMP_WAIT_POLICY unset). On a
 * machine where another job holds a core, the spinning thread takes time from the one doing
 * the serial work: on 2 cores with one busy, the default 2 threads took 2.43 to 2.64 s on the
 * horse against 2.32 s for 1 thread; passive waiting, 2.19 to 2.28 s (and 1.72 s against
 * 1.76 s on an idle machine). On an idle machine the spinning costs CPU time only: the skull
 * took 3.75 s of CPU for 2.31 s of wall time, passive 3.15 s for 2.35 s.
 *
 * libgomp reads its environment once, in its own initialiser, before main. Setting the
 * variable from the executable's pre-initialiser (ELF DT_PREINIT_ARRAY, which the dynamic
 * loader runs before any shared library's initialiser) does not work with glibc 2.36: there
 * `environ` is still null, setenv starts a new environment, and libc's own initialiser puts the
 * original back before libgomp reads it (an earlier version of this header did just that, and
 * the threads kept spinning). So the pre-initialiser, given the original environment, starts
 * the program again (execve of /proc/self/exe, same arguments) with OMP_WAIT_POLICY=passive
 * added, about 60 ms of start-up; a value the user set is kept, and if the exec fails the run
 * goes on as it is. Include this header in one file of an executable. Library users set
 * OMP_WAIT_POLICY=passive in their environment (docs/benchmarks.md).
 */
#pragma once

#include <cstring>
#include <unistd.h>

namespace pcl_astar {
namespace tools {

inline void
passiveOpenMp(int, char** argv, char** envp)
{
  // Only the arguments given (no libc state: this runs before libc's initialiser).
  std::size_t count = 0;
  for (; envp != nullptr && envp[count] != nullptr; ++count)
    if (std::strncmp(envp[count], "OMP_WAIT_POLICY=", 16) == 0)
      return; // the user's choice (or this is the second start)
  constexpr std::size_t kMaxEnv = 4096;
  if (argv == nullptr || count + 2 > kMaxEnv)
    return;
  static char policy[] = "OMP_WAIT_POLICY=passive";
  static char* env[kMaxEnv];
  for (std::size_t k = 0; k < count; ++k)
    env[k] = envp[k];
  env[count] = policy;
  env[count + 1] = nullptr;
  ::execve("/proc/self/exe", argv, env); // returns only on failure: go on spinning
}

// Runs before the shared libraries' initialisers (ELF DT_PREINIT_ARRAY; executables only).
__attribute__((section(".preinit_array"), used)) static void (*const kPassiveOpenMp)(int, char**, char**) =
    &passiveOpenMp;

} // namespace tools
} // namespace pcl_astar
