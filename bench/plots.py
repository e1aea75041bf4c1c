#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Plots of bench/run_all.sh's tables (Figures 8 to 10 of Lien 2007, and the scaling run).

    /usr/bin/python3 bench/plots.py WORK_DIR IMAGE_DIR

WORK_DIR holds the Markdown tables that run_all.sh saved (fig8_<mode>.md, fig9_<0|1>.md,
fig10_<coverage>.md) and scaling.csv (points, seconds, peak_kb). Needs Debian's
python3-matplotlib. Prints the fitted scaling exponents."""
import csv
import glob
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def table(path):
    """Rows of a bench_models Markdown table as dicts: model, guards, seconds."""
    rows = []
    with open(path) as f:
        for line in f:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) < 8 or cells[0] in ("model", "") or cells[0].startswith("---"):
                continue
            rows.append({"model": cells[0].split(".")[0],
                         "guards": float(cells[4].split()[0]),
                         "seconds": float(cells[7])})
    return rows


def bars(ax, groups, labels, key, title, ylabel, log=False):
    models = [r["model"] for r in groups[0]]
    width = 0.8 / len(groups)
    for g, (rows, label) in enumerate(zip(groups, labels)):
        by = {r["model"]: r[key] for r in rows}
        ax.bar([i + g * width for i in range(len(models))], [by.get(m, 0) for m in models],
               width, label=label)
    ax.set_xticks([i + 0.4 - width / 2 for i in range(len(models))])
    ax.set_xticklabels(models, rotation=30)
    ax.set_title(title)
    ax.set_ylabel(ylabel)
    if log:
        ax.set_yscale("log")
    ax.legend(fontsize=8)


def figure(work, img, stem, variants, labels, title):
    paths = [os.path.join(work, f"{stem}_{v}.md") for v in variants]
    if not all(os.path.exists(p) for p in paths):
        return
    groups = [table(p) for p in paths]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    bars(axes[0], groups, labels, "guards", title + ": guards", "guards (mean)", log=True)
    bars(axes[1], groups, labels, "seconds", title + ": seconds", "seconds (mean)")
    fig.tight_layout()
    fig.savefig(os.path.join(img, f"{stem}.png"), dpi=90)
    plt.close(fig)
    print(f"wrote {os.path.join(img, stem + '.png')}")


def fit(xs, ys):
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    b = sum((a - mx) * (c - my) for a, c in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)
    return b, math.exp(my - b * mx)


def scaling(work, img):
    path = os.path.join(work, "scaling.csv")
    if not os.path.exists(path):
        return
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if len(rows) < 2:
        return
    n = [float(r["points"]) for r in rows]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, key, label in ((axes[0], "seconds", "seconds"), (axes[1], "peak_mb", "peak memory (MB)")):
        y = [float(r[key]) for r in rows]
        b, a = fit(n, y)
        ax.loglog(n, y, "o-", label=f"measured (exponent {b:.2f})")
        ax.loglog(n, [a * x ** b for x in n], "--", label=f"fit: {a:.3g} n^{b:.2f}")
        ax.set_xlabel("points")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        print(f"scaling exponent of {key}: {b:.2f}")
    axes[0].set_title("decomposition time against points")
    axes[1].set_title("peak resident memory against points")
    fig.tight_layout()
    fig.savefig(os.path.join(img, "scaling.png"), dpi=90)
    plt.close(fig)
    print(f"wrote {os.path.join(img, 'scaling.png')}")


def main(work, img):
    os.makedirs(img, exist_ok=True)
    figure(work, img, "fig8", ["none", "limited", "full"],
           ["no expansion", "limited (A*-EXPAND2)", "full (A*-EXPAND)"], "Figure 8")
    figure(work, img, "fig9", ["0", "1"], ["flat scan", "box tree"], "Figure 9")
    cov = sorted(os.path.basename(p)[6:-3] for p in glob.glob(os.path.join(work, "fig10_*.md")))
    figure(work, img, "fig10", cov, [f"{float(c) * 100:g}%" for c in cov], "Figure 10")
    scaling(work, img)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
