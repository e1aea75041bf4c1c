#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Open3D's normal estimation + orient_normals_consistent_tangent_plane on the clouds that
bench_normals --write DIR wrote (x y z + face normals), for a side-by-side comparison.

    /usr/bin/python3 bench/open3d_normals.py DIR [k_normals=16] [k_orient=10]

Uses Debian's python3-open3d (0.16), so run it with /usr/bin/python3. Prints a Markdown table:
the fraction of normals pointing outward (Open3D does not choose an outward sign, so the
fraction consistent up to one global flip is given too) and the seconds of each step."""
import glob
import os
import sys
import time

import numpy as np
import open3d as o3d

folder = sys.argv[1]
k_normals = int(sys.argv[2]) if len(sys.argv) > 2 else 16
k_orient = int(sys.argv[3]) if len(sys.argv) > 3 else 10
o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
print("| model | points | Open3D outward | Open3D consistent (up to one flip) | estimate s | orient s |")
print("|---|---|---|---|---|---|")
for path in sorted(glob.glob(os.path.join(folder, "*.pcd"))):
    truth = o3d.io.read_point_cloud(path)
    true_n = np.asarray(truth.normals).copy()
    pcd = o3d.geometry.PointCloud(truth.points)
    t0 = time.perf_counter()
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(k_normals))
    t1 = time.perf_counter()
    pcd.orient_normals_consistent_tangent_plane(k_orient)
    t2 = time.perf_counter()
    dots = np.sum(np.asarray(pcd.normals) * true_n, axis=1)
    outward = float(np.mean(dots > 0))
    name = os.path.splitext(os.path.basename(path))[0]
    print(f"| {name} | {len(true_n)} | {outward:.4f} | {max(outward, 1 - outward):.4f} | "
          f"{t1 - t0:.2f} | {t2 - t1:.2f} |", flush=True)
