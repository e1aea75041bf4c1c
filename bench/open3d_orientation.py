#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Open3D's normal estimation + orient_normals_consistent_tangent_plane on the x-y-z-only
clouds that bench_robustness --dump DIR wrote (DIR/<model>_<N>_<case>.pcd: the positions given,
the true normals in the normal fields; zero for outliers), for a side-by-side comparison.

    /usr/bin/python3 bench/open3d_orientation.py DIR [OURS.md] [k_normals=16] [k_orient=10]

Open3D sees the positions only: the normals it estimates are scored against the true ones on
the points that have one (outliers have none). Open3D does not choose an outward sign, so the
fraction consistent up to one global flip is given too. Without OURS.md prints a Markdown table
of Open3D's figures; with OURS.md (bench_robustness's table for the same clouds) prints one
table with the decomposition's guards and outward fraction beside Open3D's.

Uses Debian's python3-open3d (0.16), so run it with /usr/bin/python3."""
import glob
import os
import sys
import time

import numpy as np
import open3d as o3d


def open3d_rows(folder, k_normals, k_orient):
    """Per (model, N, case): points, outward, consistent up to a flip, estimate s, orient s."""
    rows = {}
    for path in sorted(glob.glob(os.path.join(folder, "*.pcd"))):
        stem, n, case = os.path.splitext(os.path.basename(path))[0].rsplit("_", 2)
        given = o3d.io.read_point_cloud(path)
        true_n = np.asarray(given.normals).copy()
        pcd = o3d.geometry.PointCloud(given.points)  # positions only
        t0 = time.perf_counter()
        pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(k_normals))
        t1 = time.perf_counter()
        pcd.orient_normals_consistent_tangent_plane(k_orient)
        t2 = time.perf_counter()
        scored = np.linalg.norm(true_n, axis=1) > 0
        dots = np.sum(np.asarray(pcd.normals)[scored] * true_n[scored], axis=1)
        outward = float(np.mean(dots > 0))
        rows[(stem, n, case)] = (len(true_n), outward, max(outward, 1 - outward), t1 - t0, t2 - t1)
        print(f"[open3d] {stem} {n} {case}: outward {outward:.4f}, {t2 - t0:.2f} s",
              file=sys.stderr, flush=True)
    return rows


def our_rows(path):
    """bench_robustness's table: its column names, and per (model stem, N, case) its cells by
    column name."""
    rows, header = {}, None
    with open(path) as f:
        for line in f:
            if not line.startswith("|") or line.startswith("|---"):
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if header is None:
                header = cells
                continue
            if len(cells) < len(header):
                continue  # a model not found, a failed case
            row = dict(zip(header, cells))
            rows[(row["model"].split(".")[0], row["N"], row["case"])] = row
    return header, rows


def main():
    args = [a for a in sys.argv[1:]]
    folder = args.pop(0)
    ours = args.pop(0) if args and not args[0].isdigit() else None
    k_normals = int(args[0]) if len(args) > 0 else 16
    k_orient = int(args[1]) if len(args) > 1 else 10
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    theirs = open3d_rows(folder, k_normals, k_orient)
    if ours is None:
        print("| model | N | case | points | Open3D outward | Open3D consistent (up to one flip) "
              "| estimate s | orient s |")
        print("|---|---|---|---|---|---|---|---|")
        for (stem, n, case), (pts, out, cons, te, to) in sorted(theirs.items()):
            print(f"| {stem} | {n} | {case} | {pts} | {out * 100:.2f}% | {cons * 100:.2f}% | "
                  f"{te:.2f} | {to:.2f} |")
        return
    header, mine = our_rows(ours)
    cols = []  # our columns, Open3D's after our outward and our seconds
    for h in header:
        cols.append(h)
        if h == "outward":
            cols += ["Open3D outward", "Open3D up to one flip"]
        if h == "seconds":
            cols.append("Open3D s")
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for key, row in mine.items():  # in the bench's order
        o = theirs.get(key)  # none for the cases that give normals: nothing to estimate
        cells = []
        for h in header:
            cells.append(row[h])
            if h == "outward":
                cells += [f"{o[1] * 100:.2f}%", f"{o[2] * 100:.2f}%"] if o else ["-", "-"]
            if h == "seconds":
                cells.append(f"{o[3] + o[4]:.2f}" if o else "-")
        print("| " + " | ".join(cells) + " |")

if __name__ == "__main__":
    main()
