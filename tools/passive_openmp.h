/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * OpenMP's idle threads wait passively in the tools unless the user says otherwise.
 *
 * libgomp's threads spin for a while after each parallel region (OMP_WAIT_POLICY unset). On a
 * machine where another job holds a core, the spinning thread takes time from the one doing
 * the serial work: on 2 cores with one busy, the default 2 threads took 2.43 to 2.64 s on the
 * horse against 2.32 s for 1 thread; passive waiting, 2.19 to 2.28 s (and 1.72 s against
 * 1.76 s on an idle machine). libgomp reads its environment in its own initialiser, before
 * main, so the variable is set from the executable's pre-initialisers, which the dynamic
 * loader runs before any shared library's. Include this header in one file of an executable.
 * Library users set OMP_WAIT_POLICY=passive in their environment (docs/benchmarks.md).
 */
#pragma once

#include <cstdlib>

namespace pcl_astar {
namespace tools {

inline void
passiveOpenMp(int, char**, char**)
{
  ::setenv("OMP_WAIT_POLICY", "passive", 0); // 0: a value the user set is kept
}

// Runs before the shared libraries' initialisers (ELF DT_PREINIT_ARRAY; executables only).
__attribute__((section(".preinit_array"), used)) static void (*const kPassiveOpenMp)(int, char**, char**) =
    &passiveOpenMp;

} // namespace tools
} // namespace pcl_astar
