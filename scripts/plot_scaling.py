#!/usr/bin/python3
"""Cost per particle-step against size, from a scaling CSV of bench/perf_suite.py.

usage: scripts/plot_scaling.py CSV OUT.png

Three panels against the particle count (log): the steady cost per particle-step (summary.json
"steady": without the start-up), the steady PPE iterations a step, and the solve's cost per
particle and iteration; one line per solver and thread count.
"""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["exit_code"] == "0" and r.get("steady_us_per_particle_step")]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    keys = sorted({(r["solver"], int(r["threads"])) for r in rows})
    for k, (solver, threads) in enumerate(keys):
        g = sorted((r for r in rows if r["solver"] == solver and int(r["threads"]) == threads), key=lambda r: int(r["particles"]))
        n = [int(r["particles"]) for r in g]
        style = dict(marker="o", ls="-" if threads == 2 else "--", color=f"C{['cg-ssor', 'cg-amg'].index(solver) if solver in ('cg-ssor', 'cg-amg') else 2}",
                     label=f"{solver}, {threads} thread{'s' if threads > 1 else ''}")
        axes[0].plot(n, [float(r["steady_us_per_particle_step"]) for r in g], **style)
        axes[1].plot(n, [float(r["steady_ppe_iterations"]) for r in g], **style)
        axes[2].plot(n, [float(r["solve_ns_per_particle_iteration"]) for r in g], **style)
    for ax, t in zip(axes, ["µs per particle-step (steady)", "PPE iterations a step (steady)",
                            "solve ns per particle and iteration"]):
        ax.set_xscale("log")
        ax.set_xlabel("particles")
        ax.set_title(t, fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.set_ylim(bottom=0)
    axes[1].set_yscale("log")
    axes[1].set_ylim(5, 1000)
    axes[0].legend(fontsize=8)
    fig.suptitle("dam break, 4.5e3 to 9.7e5 particles (2D)", fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)
    print("wrote", sys.argv[2])


if __name__ == "__main__":
    main()
