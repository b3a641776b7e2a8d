#!/usr/bin/python3
"""Figures of the performance suite (bench/perf_suite.py) from its CSVs.

usage: scripts/plot_perf.py [--dir docs/figures]

Reads DIR/perf_scaling.csv, perf_phases.csv and perf_solvers.csv (whichever exist; failed
runs are left out) and writes, next to them:
  perf_scaling.png  µs per particle-step (left) and mean PPE iterations (right) against the
                    particle count, one curve per solver and thread count;
  perf_phases.png   share of the wall time of each phase, one stacked bar per case and thread
                    count (`other` = wall time not in any phase: set-up, DEM, the final
                    checkpoint);
  perf_solvers.png  wall time of each pressure solver at each size (bars), the fastest marked.
"""
import argparse, csv, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Patch

PHASES = ["grid", "explicit", "pnd", "assembly", "solve", "correction", "shifting", "erosion", "dem", "boundaries", "output",
          "other"]


def f(r, k):
    try:
        return float(r.get(k, "") or 0)
    except ValueError:
        return 0.0


def rows(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as fh:
        return [r for r in csv.DictReader(fh) if r.get("exit_code", "0") == "0" and f(r, "wall_s") > 0]


def scaling(d):
    rs = rows(os.path.join(d, "perf_scaling.csv"))
    if not rs:
        return False
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    curves = {}
    for r in rs:
        curves.setdefault((r["solver"], int(f(r, "threads"))), []).append(r)
    for (solver, threads), c in sorted(curves.items()):
        c.sort(key=lambda r: f(r, "particles"))
        n = [f(r, "particles") for r in c]
        style = "o-" if threads > 1 else "s--"
        lab = f"{solver}, {threads} thread{'s' if threads > 1 else ''}"
        ax[0].plot(n, [f(r, "us_per_particle_step") for r in c], style, label=lab)
        ax[1].plot(n, [f(r, "mean_ppe_iterations") for r in c], style, label=lab)
    for a in ax:
        a.set_xscale("log")
        a.set_xlabel("particles (walls and dummies included)")
        a.grid(True, which="both", alpha=0.3)
    ax[0].set_ylabel("µs per particle-step")
    ax[0].set_ylim(bottom=0)
    ax[1].set_yscale("log")
    ax[1].set_ylabel("mean PPE iterations per step")
    ax[0].legend(fontsize=8)
    t = sorted({r["sim_time"] for r in rs})
    fig.suptitle(f"dam break, first {', '.join(t)} s simulated", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "perf_scaling.png"), dpi=120)
    plt.close(fig)
    return True


def phases(d):
    rs = rows(os.path.join(d, "perf_phases.csv"))
    if not rs:
        return False
    fig, ax = plt.subplots(figsize=(max(6, 1.6 * len(rs) + 3), 4.5))
    labels = [f"{r['label']}\n{r['threads']} thr, {f(r, 'wall_s'):.3g} s" for r in rs]
    bottom = [0.0] * len(rs)
    cmap = plt.get_cmap("tab20")
    for i, p in enumerate(PHASES):
        v = [100 * f(r, f"{p}_share") for r in rs]
        if not any(v):
            continue
        ax.bar(labels, v, bottom=bottom, label=p, color=cmap(i))
        bottom = [b + x for b, x in zip(bottom, v)]
    ax.set_ylabel("share of the wall time (%)")
    ax.set_ylim(0, 105)
    ax.tick_params(axis="x", labelsize=8)
    ax.legend(fontsize=8, bbox_to_anchor=(1.01, 1), loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "perf_phases.png"), dpi=120)
    plt.close(fig)
    return True


def solvers(d):
    rs = rows(os.path.join(d, "perf_solvers.csv"))
    if not rs:
        return False
    groups = list(dict.fromkeys((r["spacing_m"], r["threads"]) for r in rs))
    names = list(dict.fromkeys(r["solver"] for r in rs))
    fig, ax = plt.subplots(figsize=(max(6, 2.2 * len(groups) + 2), 4.2))
    w = 0.8 / max(1, len(names))
    for j, s in enumerate(names):
        for i, g in enumerate(groups):
            r = next((r for r in rs if (r["spacing_m"], r["threads"]) == g and r["solver"] == s), None)
            if r is None:
                continue
            x = i + (j - (len(names) - 1) / 2) * w
            ax.bar(x, f(r, "wall_s"), w, color=f"C{j}",
                   edgecolor="k" if r.get("fastest") == "1" else None, linewidth=1.5)
            if r.get("fastest") == "1":
                ax.annotate("fastest", (x, f(r, "wall_s")), ha="center", va="bottom", fontsize=7)
    n = {g: next(r["particles"] for r in rs if (r["spacing_m"], r["threads"]) == g) for g in groups}
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels([f"l0 = {1000 * float(g[0]):g} mm\n{n[g]} particles, {g[1]} thr" for g in groups], fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("wall time (s)")
    ax.legend(handles=[Patch(color=f"C{j}", label=s) for j, s in enumerate(names)], fontsize=8)
    t = sorted({r["sim_time"] for r in rs})
    ax.set_title(f"pressure solvers end to end: dam break, first {', '.join(t)} s", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "perf_solvers.png"), dpi=120)
    plt.close(fig)
    return True


def main():
    ap = argparse.ArgumentParser(description="figures of bench/perf_suite.py")
    ap.add_argument("--dir", default=os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                                  "docs", "figures"))
    d = ap.parse_args().dir
    for name, fn in (("perf_scaling", scaling), ("perf_phases", phases), ("perf_solvers", solvers)):
        print(f"plot_perf: {os.path.join(d, name + '.png')}" if fn(d) else f"plot_perf: no rows for {name}, no figure")
    return 0


if __name__ == "__main__":
    sys.exit(main())
