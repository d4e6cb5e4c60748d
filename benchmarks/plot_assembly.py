#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Plots of the assembly benchmark (benchmarks/assembly_benchmark.cpp) from its runs.csv.

    plot_assembly.py RUNS_CSV OUT_DIR

Per scenario, into OUT_DIR:
  assembly_<scenario>_makespan.png  execution time (makespan) vs m for stamp and fixed-time
                                    (median, 25/75 percentile bars, the lower bound) and the
                                    speedup of stamp over fixed-time (paper Fig. 8 / 12)
  assembly_<scenario>_compute.png   relative computation time split vs m, stamp and fixed-time
                                    side by side (paper Fig. 9 / 11), and the median total
Only solved runs enter the statistics (the tables in summary.md list the others).
"""
import csv
import math
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

METHODS = ("stamp", "fixed-time")
COLOURS = {"stamp": "tab:blue", "fixed-time": "tab:orange"}
PARTS = (("keyframes_s", "keyframes", "tab:green"),
         ("path_planning_s", "path planning", "tab:blue"),
         ("postprocess_s", "post-processing", "tab:purple"),
         ("validation_s", "validation", "tab:gray"))
ORDER = {"tower": 0, "wall": 1, "well": 2, "pavilion": 3}


def quantile(values, q):
    """Linear interpolation between order statistics (as the C++ tables do)."""
    v = sorted(values)
    if not v:
        return math.nan
    pos = q * (len(v) - 1)
    lo = int(math.floor(pos))
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (pos - lo) * (v[hi] - v[lo])


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["robots"] = int(r["robots"])
        r["solved"] = r["solved"] == "1"
        for k, v in list(r.items()):
            if k.endswith("_s") or k == "makespan_ratio":
                r[k] = float(v) if v not in ("", "nan") else math.nan
    return rows


def plot_makespan(scenario, rows, out):
    # The speedup panel only where both methods ran (a stamp-only sweep such as --scaling
    # gets the makespan panel alone).
    both = {r["method"] for r in rows} >= {"stamp", "fixed-time"}
    fig, axes = plt.subplots(1, 2 if both else 1, figsize=(10, 4) if both else (5.5, 4), squeeze=False)
    ax = axes[0][0]
    ms = sorted({r["robots"] for r in rows})
    medians = {}
    for method in METHODS:
        xs, med, lo, hi = [], [], [], []
        for m in ms:
            v = [r["makespan_s"] for r in rows if r["robots"] == m and r["method"] == method and r["solved"]]
            if not v:
                continue
            xs.append(m)
            med.append(quantile(v, 0.5))
            lo.append(med[-1] - quantile(v, 0.25))
            hi.append(quantile(v, 0.75) - med[-1])
            medians[(method, m)] = med[-1]
        if xs:
            ax.errorbar(xs, med, yerr=[lo, hi], marker="o", capsize=3, label=method, color=COLOURS[method])
    bx, bv = [], []
    for m in ms:
        v = [r["lower_bound_s"] for r in rows if r["robots"] == m and r["solved"] and math.isfinite(r["lower_bound_s"])]
        if v:
            bx.append(m)
            bv.append(statistics.median(v))
    if bx:
        ax.plot(bx, bv, linestyle="--", color="black", label="lower bound")
    ax.set_xlabel("number of robots m")
    ax.set_ylabel("execution time (makespan) [s]")
    ax.set_title(f"{scenario}: execution time")
    ax.set_xticks(ms)
    ax.grid(True, alpha=0.3)
    ax.legend()
    if both:
        ax2 = axes[0][1]
        sx = [m for m in ms if ("stamp", m) in medians and ("fixed-time", m) in medians]
        sv = [medians[("fixed-time", m)] / medians[("stamp", m)] for m in sx]
        if sx:
            ax2.plot(sx, sv, marker="o", color="tab:red")
        ax2.axhline(1.0, color="black", linewidth=0.8)
        ax2.set_xlabel("number of robots m")
        ax2.set_ylabel("speedup (fixed-time / stamp makespan)")
        ax2.set_title(f"{scenario}: speedup of stamp")
        ax2.set_xticks(ms)
        ax2.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"assembly_{scenario}_makespan.png"), dpi=110)
    plt.close(fig)


def plot_compute(scenario, rows, out):
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    ms = sorted({r["robots"] for r in rows})
    for ax, method in zip(axes[:2], METHODS):
        bottoms = [0.0] * len(ms)
        shares = {key: [] for key, _, _ in PARTS}
        others = []
        for m in ms:
            sel = [r for r in rows if r["robots"] == m and r["method"] == method and r["solved"]]
            total = sum(r["total_s"] for r in sel)
            acc = 0.0
            for key, _, _ in PARTS:
                s = sum(r[key] for r in sel) / total if total > 0 else 0.0
                shares[key].append(100.0 * s)
                acc += s
            others.append(100.0 * (1.0 - acc) if total > 0 else 0.0)
        for key, label, colour in PARTS:
            ax.bar(ms, shares[key], bottom=bottoms, label=label, color=colour)
            bottoms = [b + s for b, s in zip(bottoms, shares[key])]
        ax.bar(ms, others, bottom=bottoms, label="other", color="tab:olive")
        ax.set_ylim(0, 100)
        ax.set_xticks(ms)
        ax.set_xlabel("number of robots m")
        ax.set_ylabel("share of computation time [%]")
        ax.set_title(f"{scenario}: {method}")
    # One legend for both stacked-bar panels, below them: inside a panel it covers bars.
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    ax = axes[2]
    for method in METHODS:
        xs, med = [], []
        for m in ms:
            v = [r["total_s"] for r in rows if r["robots"] == m and r["method"] == method and r["solved"]]
            if v:
                xs.append(m)
                med.append(quantile(v, 0.5))
        if xs:
            ax.plot(xs, med, marker="o", label=method, color=COLOURS[method])
    ax.set_xticks(ms)
    ax.set_xlabel("number of robots m")
    ax.set_ylabel("median total computation time [s]")
    ax.set_title(f"{scenario}: computation time")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(os.path.join(out, f"assembly_{scenario}_compute.png"), dpi=110)
    plt.close(fig)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    rows = load(argv[1])
    os.makedirs(argv[2], exist_ok=True)
    scenarios = sorted({r["scenario"] for r in rows}, key=lambda s: (ORDER.get(s, 100), s))
    for s in scenarios:
        sel = [r for r in rows if r["scenario"] == s]
        plot_makespan(s, sel, argv[2])
        plot_compute(s, sel, argv[2])
        print(f"plot_assembly.py: {argv[2]}/assembly_{s}_makespan.png, assembly_{s}_compute.png")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
