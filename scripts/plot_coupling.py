#!/usr/bin/python3
"""Figures of the dem mode (docs/coupling.md): settling velocity against the Dallavalle law,
and the bed profile of the backfill case at its first and last snapshot.

usage: scripts/plot_coupling.py SETTLING_OUT BACKFILL_OUT FIGURE_DIR [RELEASE_OUT...]
  SETTLING_OUT, BACKFILL_OUT: output directories of `scour run` on cases/settling_grain.toml
  and cases/backfill.toml.
  RELEASE_OUT: output directories of the backfill case with its release shifted (the long
  test's runs); their final bed profiles are drawn thin, with the criterion's limit.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def dallavalle(d=0.01, rho_s=2650.0, rho=1000.0, nu=1e-6, g=9.81):
    lo, hi = 1e-6, 10.0
    for _ in range(200):
        w = 0.5 * (lo + hi)
        cd = (0.63 + 4.8 / (w * d / nu) ** 0.5) ** 2
        if 4 * (rho_s / rho - 1) * g * d / (3 * cd) - w * w > 0:
            lo = w
        else:
            hi = w
    return 0.5 * (lo + hi)


settle, backfill, figdir = sys.argv[1:4]
s = read_csv(os.path.join(settle, "series.csv"))
w = dallavalle()
plt.figure(figsize=(6, 3.5))
plt.plot(s["time"], [-v for v in s["grain_w"]], label="dem mode, 2D MPS, l0 = d = 10 mm")
plt.axhline(w, color="k", ls="--", label="Dallavalle terminal velocity %.3f m/s" % w)
plt.axhspan(0.9 * w, 1.1 * w, color="0.9", label="±10 %")
plt.xlabel("t (s)")
plt.ylabel("fall velocity −w (m/s)")
plt.legend(loc="lower right", fontsize=8)
plt.tight_layout()
plt.savefig(os.path.join(figdir, "settling_grain.png"), dpi=120)

def profiles(out):
    bed = {}
    with open(os.path.join(out, "bed.csv")) as f:
        for r in csv.DictReader(f):
            bed.setdefault(float(r["time"]), []).append((float(r["x"]), float(r["z_bed"])))
    return bed


bed = profiles(backfill)
times = sorted(bed)
plt.figure(figsize=(6, 3.5))
for extra in sys.argv[4:]:
    b = profiles(extra)
    xs, zs = zip(*sorted(b[max(b)]))
    plt.step(xs, zs, where="mid", color="0.6", lw=0.8,
             label="t = %.2f s, shifted releases" % max(b) if extra == sys.argv[4] else None)
for t in (times[0], times[-1]):
    xs, zs = zip(*sorted(bed[t]))
    plt.step(xs, zs, where="mid", label="t = %.2f s" % t)
plt.axhline(0.05, color="k", ls=":", label="reference (level bed)")
plt.axhline(0.035, color="r", ls="--", lw=0.8, label="half the hole's depth (criterion)")
plt.xlabel("x (m)")
plt.ylabel("bed surface z_b (m)")
plt.legend(fontsize=7, loc="lower left")
plt.tight_layout()
plt.savefig(os.path.join(figdir, "backfill_bed.png"), dpi=120)
