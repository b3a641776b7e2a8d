#!/usr/bin/python3
"""Run cases/backfill.toml with its release shifted by fractions of a spacing and tabulate the
backfill criterion (final depth at most half the initial, flanks at most 35 degrees) per release (docs/coupling.md section 6).

Usage: scripts/backfill_releases.py EXE OUTDIR [--jobs N] [--reuse]

EXE is a built `scour`; each release runs on one thread (`--threads 1`), N of them at a time
(default 2). The table (markdown, on stdout, and OUTDIR/releases.csv) has, per release, the
final scour depth (last `scour_depth_max` of series.csv), the steepest deposit slope (the
least-squares line through 5 consecutive columns of the final sand surface (bed.csv z_sand) within
0.08-0.22 m, as tests/validation/test_validation_coupling_long.cpp measures it), the grains
whose final centre lies in the hole (0.1 < x < 0.2; bed particles that were grains), the
resettled and still-moving grain counts, and whether the criterion (depth <= half the
initial one, slope <= 35 deg) is met.
"""
import argparse
import csv
import math
import pathlib
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import h5py
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
# The long test's six, then six more (docs/coupling.md section 6), in metres.
SHIFTS = [(0.0, 0.0), (0.0015, 0.0), (0.003, 0.0), (-0.001, 0.001), (-0.0025, 0.002), (-0.004, 0.0015),
          (0.0005, 0.0), (0.002, 0.0005), (0.0035, 0.001), (-0.0005, 0.0015), (-0.002, 0.002), (-0.0035, 0.0025)]
REPOSE_DEG = 35.0


def shifted_case(dx, dz, path):
    text = (ROOT / "cases" / "backfill.toml").read_text()
    box = text.index("[[sediment_box]]")
    nxt = text.index("\n[", box + 1)
    block = text[box:nxt]

    def move(m):
        return f"{m.group(1)} = [{float(m.group(2)) + dx:.6g}, {float(m.group(3)) + dz:.6g}]"

    block, n = re.subn(r"(min|max) = \[([-0-9.e]+), ([-0-9.e]+)\]", move, block)
    if n != 2:
        sys.exit("backfill_releases.py: cases/backfill.toml: expected min and max in [[sediment_box]]")
    path.write_text(text[:box] + block + text[nxt:])


def steepest_slope_deg(profile, lo, hi, w):
    worst = 0.0
    for a in range(len(profile) - w + 1):
        win = profile[a:a + w]
        if win[0][0] < lo or win[-1][0] > hi:
            continue
        x = np.array([p[0] for p in win])
        z = np.array([p[1] for p in win])
        sxz = ((x - x.mean()) * (z - z.mean())).sum()
        sxx = ((x - x.mean()) ** 2).sum()
        worst = max(worst, math.degrees(math.atan(abs(sxz / sxx))))
    return worst


def run_one(exe, outdir, reuse, k, shift):
    d = outdir / f"release_{k}"
    d.mkdir(parents=True, exist_ok=True)
    case = d / "backfill.toml"
    shifted_case(*shift, case)
    out = d / "out"
    if reuse and (out / "summary.json").exists():
        r = subprocess.CompletedProcess([], 0, "", "")
    else:
        r = subprocess.run([exe, "run", str(case), "--quiet", "--threads", "1", "--out", str(out)],
                           capture_output=True, text=True, env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"})
    row = {"dx_mm": shift[0] * 1e3, "dz_mm": shift[1] * 1e3, "exit": r.returncode}
    if r.returncode != 0:
        row["note"] = (r.stdout + r.stderr).strip().splitlines()[-1] if (r.stdout + r.stderr).strip() else ""
        return row
    with open(out / "series.csv") as f:
        rows = list(csv.DictReader(f))
    last = rows[-1]
    d0, d1 = float(rows[0]["scour_depth_max"]), float(last["scour_depth_max"])
    prof = {}
    with open(out / "bed.csv") as f:
        # the sand surface (runs made before it existed: the top of the bed particles)
        for t, x, z in ((float(a["time"]), float(a["x"]), float(a.get("z_sand", a["z_bed"]))) for a in csv.DictReader(f)):
            prof.setdefault(t, []).append((x, z))
    profile = sorted(prof[max(prof)])
    slope = steepest_slope_deg(profile, 0.08, 0.22, 5)
    # Grains that rejoined the bed in the hole: bed particles (kinds 0 and 1) with 0.1 < x < 0.2
    # in the last snapshot less those in the first (resettled grains leave the DEM state).
    with h5py.File(out / "particles.h5", "r") as h:
        snaps = h["snapshots"]
        names = sorted(snaps)

        def bed_in_hole(name):
            g = snaps[name]
            x = g["position"][:, 0]
            return int((((g["kind"][:] == 0) | (g["kind"][:] == 1)) & (x > 0.1) & (x < 0.2)).sum())

        in_hole = bed_in_hole(names[-1]) - bed_in_hole(names[0])
    row.update(depth0_m=d0, depth_m=d1, slope_deg=slope, in_hole=in_hole,
               resettled=int(float(last["n_resettled"])), moving=int(float(last["n_sediment"])),
               meets=d1 <= 0.5 * d0 and slope <= REPOSE_DEG)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("exe")
    ap.add_argument("outdir", type=pathlib.Path)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--reuse", action="store_true", help="tabulate existing runs in OUTDIR, run only the missing ones")
    a = ap.parse_args()
    a.outdir.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(lambda ks: run_one(a.exe, a.outdir, a.reuse, *ks), enumerate(SHIFTS)))
    keys = ["dx_mm", "dz_mm", "exit", "depth0_m", "depth_m", "slope_deg", "in_hole", "resettled", "moving", "meets", "note"]
    with open(a.outdir / "releases.csv", "w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)
    print("| (dx, dz) mm | final depth (m) | slope | in hole | resettled / moving | meets it |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        if r["exit"] != 0:
            print(f"| ({r['dx_mm']:g}, {r['dz_mm']:g}) | exit {r['exit']}: {r.get('note', '')} | | | | **no** |")
            continue
        print(f"| ({r['dx_mm']:g}, {r['dz_mm']:g}) | {r['depth_m']:.5f} | {r['slope_deg']:.1f}° | {r['in_hole']} | "
              f"{r['resettled']} / {r['moving']} | {'yes' if r['meets'] else '**no**'} |")
    print(f"{sum(bool(r.get('meets')) for r in rows)} of {len(rows)} releases meet the criterion")


if __name__ == "__main__":
    main()
