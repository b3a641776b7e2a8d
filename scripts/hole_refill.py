#!/usr/bin/python3
"""How much of a scour hole's area refills after its peak, per ensemble (sand surface).

usage: scripts/hole_refill.py LABEL=ENSEMBLE_DIR [LABEL=ENSEMBLE_DIR ...] [--x 0.1 0.8] [--surface z_sand|z_bed]

For each member (ENSEMBLE_DIR/members/*/bed.csv) the hole's area at each snapshot is the sum,
over the bed columns with x in [X0, X1], of how far the surface lies below its initial level
(columns above it count 0), times the column width. The refill is the area's fall from its
peak to the end, as a fraction of the peak: 0 when the hole ends at its largest, 1 when it
has filled. Prints one Markdown row per ensemble: members, mean peak and final area, and the
refill's mean, standard deviation and range. A depth (scour_depth_max) reads one column and
moves in steps of a grain; the area sums the hole and sees a grain that settles anywhere in it.
"""
import argparse
import csv
import glob
import os
import statistics


def hole_areas(bed_csv, x0, x1, surface):
    by_time = {}
    with open(bed_csv) as f:
        for r in csv.DictReader(f):
            by_time.setdefault(float(r["time"]), []).append((float(r["x"]), float(r[surface])))
    times = sorted(by_time)
    ref = dict(by_time[times[0]])
    xs = sorted(ref)
    dx = xs[1] - xs[0] if len(xs) > 1 else 0.0
    return [sum(max(ref[x] - z, 0.0) for x, z in by_time[t] if x0 <= x <= x1) * dx for t in times]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="LABEL=ENSEMBLE_DIR")
    ap.add_argument("--x", nargs=2, type=float, default=[0.1, 0.8], metavar=("X0", "X1"),
                    help="the hole's columns (m; default 0.1 0.8, the seawall's hole and its rims)")
    ap.add_argument("--surface", default="z_sand", choices=["z_sand", "z_bed"])
    a = ap.parse_args()
    print(f"| ensemble | members | hole area at its peak (m², mean) | at the end | refill (peak − end) / peak: mean (std), range |")
    print("|---|---|---|---|---|")
    for spec in a.runs:
        label, d = spec.split("=", 1)
        peaks, ends, refills = [], [], []
        for bed in sorted(glob.glob(os.path.join(d, "members", "*", "bed.csv"))):
            area = hole_areas(bed, a.x[0], a.x[1], a.surface)
            top = max(area)
            peaks.append(top)
            ends.append(area[-1])
            refills.append((top - area[-1]) / top if top > 0 else 0.0)
        if not refills:
            raise SystemExit(f"{d}: no members/*/bed.csv")
        sd = statistics.stdev(refills) if len(refills) > 1 else 0.0
        print(f"| {label} | {len(refills)} | {statistics.mean(peaks):.5f} | {statistics.mean(ends):.5f} "
              f"| {statistics.mean(refills):.2f} ({sd:.2f}), {min(refills):.2f}–{max(refills):.2f} |")


if __name__ == "__main__":
    main()
