#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Hidden Point Removal (Katz et al. 2007; Open3D's hidden_point_removal) on the same clouds,
viewpoints and exact-visibility targets as bench_exact_visibility --dump DIR, side by side with
epsilon-visibility.

    /usr/bin/python3 bench/hpr_compare.py DIR

Debian's python3-open3d (0.16) is for Debian's /usr/bin/python3. HPR's one parameter, the
radius of the spherical flip, is given as a multiple of the cloud's diameter (Open3D's example
uses 100); three multiples are reported. Times are per query on one thread each (Open3D's HPR
runs Qhull serially; our query is timed single-threaded by bench_exact_visibility), measured in
the same run of bench/run_all.sh."""
import glob
import os
import sys
import time

import numpy as np
import open3d as o3d

FACTORS = (10.0, 100.0, 1000.0)


def pr(pred, truth):
    tp = np.sum(pred & truth)
    fp = np.sum(pred & ~truth)
    fn = np.sum(~pred & truth)
    return (tp / (tp + fp) if tp + fp else 1.0), (tp / (tp + fn) if tp + fn else 1.0)


def main(folder):
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    print("| model | points | viewpoints | eps-visibility P / R | "
          + " | ".join(f"HPR R = {f:g} d: P / R" for f in FACTORS)
          + " | ours ms / query | HPR ms / query (R = 100 d) | HPR / ours time |")
    print("|---|---|---|---|" + "---|" * len(FACTORS) + "---|---|---|")
    for path in sorted(glob.glob(os.path.join(folder, "*_eval.txt"))):
        name = os.path.basename(path)[: -len("_eval.txt")]
        pcd = o3d.io.read_point_cloud(os.path.join(folder, name + ".pcd"))
        pts = np.asarray(pcd.points)
        diameter = np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))
        with open(path) as f:
            head = f.readline().split()
            stride = int(head[head.index("stride") + 1])
            views, ours_s = [], None
            for line in f:
                w = line.split()
                if w[0] == "view":
                    views.append((np.array([float(w[1]), float(w[2]), float(w[3])]),
                                  np.frombuffer(w[4].encode(), np.uint8) == ord("1"),
                                  np.frombuffer(w[5].encode(), np.uint8) == ord("1")))
                elif w[0] == "ours_seconds_per_query":
                    ours_s = float(w[1])
        targets = np.arange(0, len(pts), stride)
        ours_t = np.concatenate([v[1] for v in views])
        ours_p = np.concatenate([v[2] for v in views])
        cells = []
        hpr_seconds = []
        for factor in FACTORS:
            preds = []
            for cam, truth, _ in views:
                t0 = time.perf_counter()
                _, visible = pcd.hidden_point_removal(cam, factor * diameter)
                dt = time.perf_counter() - t0
                if factor == 100.0:
                    hpr_seconds.append(dt)
                mask = np.zeros(len(pts), bool)
                mask[np.asarray(visible, dtype=np.int64)] = True
                preds.append(mask[targets][: len(truth)])
            p, r = pr(np.concatenate(preds), ours_t)
            cells.append(f"{p:.3f} / {r:.3f}")
        op, orr = pr(ours_p, ours_t)
        hpr_ms = 1000.0 * float(np.mean(hpr_seconds))
        ours_ms = 1000.0 * ours_s if ours_s else float("nan")
        print(f"| {name} | {len(pts)} | {len(views)} | {op:.3f} / {orr:.3f} | " + " | ".join(cells)
              + f" | {ours_ms:.2f} | {hpr_ms:.1f} | {hpr_ms / ours_ms:.0f}x |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1])
