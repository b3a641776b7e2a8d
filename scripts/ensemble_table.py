#!/usr/bin/python3
"""One Markdown table row per ensemble of a scour case: what docs/validation.md tabulates.

usage: scripts/ensemble_table.py LABEL=ENSEMBLE_DIR [LABEL=ENSEMBLE_DIR ...] [--probe scour_depth_max]
                                 [--ref-x 0 1.5] [--at 3,5,7,9,10]

Per ensemble (scour ensemble's output): members completed, the probe's final value as
mean ± 95 % CI (std) and its min–max, the peak of the mean series and its time, the deepest
column of the mean bed profile within --ref-x (x where the mean z_bed is lowest against the
initial profile, from bed_ensemble.csv), the shear, impact and slope-check releases as mean ± CI, and the
mean wall time of a member.

With --at T1,T2,...: instead, one row per time and one column per ensemble and probe
(scour_depth_max, the sand surface, and scour_depth_bed, the bed particles): the members' mean
± its 95 % interval at the last row of ensemble.csv at or before each time.
"""
import argparse
import csv
import json
import os


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def at_table(runs, times):
    cols = [("scour_depth_max", "sand"), ("scour_depth_bed", "bed particles")]
    series = []
    head = "| t (s) |"
    for spec in runs:
        label, d = spec.split("=", 1)
        series.append(rows(os.path.join(d, "ensemble.csv")))
        head += "".join(f" {label}, {name} |" for _, name in cols)
    print(head)
    print("|---|" + "---|" * (len(cols) * len(runs)))
    for t in times:
        line = f"| {t:g} |"
        for e in series:
            before = [r for r in e if float(r["time"]) <= t + 1e-9]
            if not before:
                line += " – |" * len(cols)
                continue
            r = before[-1]
            for probe, _ in cols:
                line += f" {float(r[probe + '_mean']):.3f} ± {float(r[probe + '_ci95']):.3f} |" if probe + "_mean" in r else " – |"
        print(line)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--probe", default="scour_depth_max")
    ap.add_argument("--ref-x", nargs=2, type=float, default=[0.0, 1.5])
    ap.add_argument("--at", help="comma-separated times (s): D_s of the mean at each, both surfaces")
    a = ap.parse_args()
    if a.at:
        at_table(a.runs, [float(t) for t in a.at.split(",")])
        return
    print(f"| ensemble | members | final {a.probe} (m): mean ± 95 % CI (std) | min–max | peak of the mean (t) "
          "| deepest column x (m) | picks shear / impact / slope | wall per member (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for spec in a.runs:
        label, d = spec.split("=", 1)
        s = json.load(open(os.path.join(d, "summary.json")))
        f = s["final"][a.probe]
        e = rows(os.path.join(d, "ensemble.csv"))
        peak = max(e, key=lambda r: float(r[a.probe + "_mean"]))
        x = "–"
        bed = os.path.join(d, "bed_ensemble.csv")
        if os.path.exists(bed):
            b = rows(bed)
            t0, t1 = b[0]["time"], b[-1]["time"]
            zc = "z_sand_mean" if "z_sand_mean" in b[0] else "z_bed_mean"  # older runs have no z_sand
            z0 = {r["x"]: float(r[zc]) for r in b if r["time"] == t0}
            last = [r for r in b if r["time"] == t1 and a.ref_x[0] <= float(r["x"]) <= a.ref_x[1]]
            if last:
                deepest = max(last, key=lambda r: z0[r["x"]] - float(r[zc]))
                x = f"{float(deepest['x']):.3f}"
        pick = lambda k: (f"{s['final'][k]['mean']:.0f} ± {s['final'][k]['ci95']:.0f}" if k in s["final"] else "–")
        walls = [r["wall_seconds"] for r in s["member_results"].values() if r["state"] == "completed"]
        print(f"| {label} | {s['completed']} of {s['members']} | {f['mean']:.3f} ± {f['ci95']:.3f} ({f['std']:.3f}) "
              f"| {f['min']:.3f}–{f['max']:.3f} | {float(peak[a.probe + '_mean']):.3f} ({float(peak['time']):.2f} s) "
              f"| {x} | {pick('n_pick_shear')} / {pick('n_pick_impact')} / {pick('n_pick_slump')} | {sum(walls) / len(walls):.0f} |")


if __name__ == "__main__":
    main()
