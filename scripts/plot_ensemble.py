#!/usr/bin/python3
"""An ensemble's probes: the mean with its 95 % confidence band, the members' spread (min to max)
and each member faintly (scour ensemble, docs/user-guide.md "Ensembles").

usage: scripts/plot_ensemble.py ENSEMBLE_DIR [--columns a,b,...] [--out FILE.png]

Default columns: the case's probes (every column of the members' series.csv between wall_s and
n_removed) and, where the scene has them, n_pick_shear, n_pick_impact and n_resettled. Default
output: ENSEMBLE_DIR/ensemble.png. Excluded members (members.csv: not completed) are not drawn.
"""
import argparse
import csv
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def table(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    data = np.array([[float(v) for v in r] for r in rows[1:] if r])
    return {h: data[:, i] for i, h in enumerate(rows[0])}, rows[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--columns")
    ap.add_argument("--out")
    a = ap.parse_args()
    ens, _ = table(os.path.join(a.dir, "ensemble.csv"))
    with open(os.path.join(a.dir, "members.csv")) as f:
        members = [r["member"] for r in csv.DictReader(f) if r["state"] == "completed"]
    runs = [table(os.path.join(a.dir, "members", m, "series.csv"))[0] for m in members]
    head = table(os.path.join(a.dir, "members", members[0], "series.csv"))[1]
    if a.columns:
        cols = a.columns.split(",")
    else:
        cols = head[head.index("wall_s") + 1:head.index("n_removed")]
        cols += [c for c in ("n_pick_shear", "n_pick_impact", "n_pick_slump", "n_resettled") if c in head]
    fig, axes = plt.subplots(len(cols), 1, figsize=(7, 2.4 * len(cols)), sharex=True, squeeze=False)
    t = ens["time"]
    for ax, c in zip(axes[:, 0], cols):
        for r in runs:
            ax.plot(r["time"], r[c], color="0.6", lw=0.6, alpha=0.6)
        ax.fill_between(t, ens[c + "_min"], ens[c + "_max"], color="tab:blue", alpha=0.12, lw=0, label="min–max")
        ax.fill_between(t, ens[c + "_mean"] - ens[c + "_ci95"], ens[c + "_mean"] + ens[c + "_ci95"], color="tab:blue", alpha=0.35, lw=0,
                        label="95 % CI of the mean")
        ax.plot(t, ens[c + "_mean"], color="tab:blue", lw=1.5, label=f"mean of {len(runs)} members")
        ax.set_ylabel(c)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    out = a.out or os.path.join(a.dir, "ensemble.png")
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
