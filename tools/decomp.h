/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_decomp's parts: what the command line says (Options), the files it writes
 * (Outputs), the input as loaded (Input), the points prepared by the library (Prepared) and
 * the decomposition's result (Result), and the steps of main that live in the files beside
 * pcl_astar_decomp.cpp: decomp_options.cpp (the flags and -h) and decomp_outputs.cpp (the
 * labelled cloud, the guards, the JSON summary and the picture).
 */
#pragma once

#include "render.h"
#include "safe_output.h"
#include "tool_common.h"

#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/core/bucket_grid.h>
#include <pcl_astar/core/threads.h>
#include <pcl_astar/io/input.h>
#include <pcl_astar/label_colours.h>
#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>
#include <pcl_astar/subsample.h>

#include <pcl/common/io.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/io/pcd_io.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>
#include <string>
#include <type_traits>
#include <unistd.h>
#include <vector>


namespace pcl_astar_decomp {

/** Everything the command line says, checked. */
struct Options {
  std::string input, output, guards, json, png;
  /** The decomposition's options, parsed straight from their flags and checked by the library
   * (DecompositionOptions::validate()). */
  pcl_astar::core::DecompositionOptions dec;
  double eps_deg = NAN; ///< -epsilon as given, in degrees (dec.epsilon holds it in radians)
  /** The input policy's options (normals, dimension, subsample), for pcl_astar::prepareInput. */
  pcl_astar::InputOptions prep;
  bool quiet = false;
  bool colour_labels = false; ///< -colour label: rgb from the components' colours
};

/** The output files, checked against the input and each other before any work. */
struct Outputs {
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  pcl_astar::tools::OutputSet set;
  std::size_t cloud = kNone, guards = kNone, json = kNone, png = kNone;
};

/** The input as loaded, and how long it took. */
struct Input {
  pcl_astar::io::LoadedInput file;
  double seconds = 0.0;
};

/** The points and normals as they go into the decomposition, and how they came to be. */
using Prepared = pcl_astar::PreparedInput;

/** The decomposition and what it gave. */
struct Result {
  pcl::StarDecomposition<pcl::PointNormal> astar;
  std::vector<pcl::PointIndices> components;
  std::vector<std::uint32_t> labels; ///< one per input point
  pcl::StarDecomposition<pcl::PointNormal>::LabelReport label_report;
  double seconds = 0.0;
  bool eps_fallback = false; ///< too few points to estimate epsilon: the library's 2 degrees
};

/** -h: every flag with its default. */
void
printHelp(const char* prog);
/** Every option, each checked with a message naming it, before any file is opened. */
bool
parseOptions(int argc, char** argv, Options& o);
/** The output files, checked against the input and each other before any work. */
bool
prepareOutputs(const Options& o, Outputs& out);
/** The labelled cloud, the guards, the JSON summary and the picture, each to its temporary
 * file, then all renamed into place together. */
bool
writeOutputs(const Options& o, const Input& in, const Prepared& p, const Result& r, Outputs& out);

} // namespace pcl_astar_decomp
