#!/usr/bin/python3
"""A/B timing of scour builds on one case: alternating runs, minimum per phase.

    /usr/bin/python3 bench/ab_runs.py [--rounds 4] [--threads 2] [--case cases/dam_break.toml]
                                      [--set key=value ...] EXE_A EXE_B [EXE_C ...]

Runs `EXE run CASE --quiet --threads T --set ... --out out/ab/NAME_ROUND` for each
executable in turn, `--rounds` times (A B A B ..., so a slow spell of the shared machine hits
both), then prints per executable the minimum and median wall time, the minimum µs per
particle-step and the minimum seconds of each phase from summary.json. On this 2-core machine
runs of one binary differ by 10-20 %, so compare builds with this, in one call, rather than
against numbers from another time. The default case and end (the 5 mm dam break to 0.4 s)
are those of the suite's phases section. Exits 1 if a run fails.
"""
import argparse, json, os, shutil, statistics, subprocess, sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PHASES = ["grid", "explicit", "pnd", "assembly", "solve", "correction"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("exes", nargs="+", help="scour executables to compare")
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--case", default=os.path.join(ROOT, "cases", "dam_break.toml"))
    ap.add_argument("--set", action="append", default=None, help="key=value (default: time.end=0.4)")
    a = ap.parse_args()
    sets = a.set if a.set is not None else ["time.end=0.4"]
    names = []
    for i, exe in enumerate(a.exes):
        if not os.access(exe, os.X_OK):
            sys.exit(f"ab_runs: {exe}: not an executable")
        names.append(f"{i}_{os.path.basename(exe)}")
    rows = {n: [] for n in names}
    for r in range(a.rounds):
        for exe, name in zip(a.exes, names):
            out = os.path.join(ROOT, "out", "ab", f"{name}_{r}")
            shutil.rmtree(out, ignore_errors=True)
            cmd = [exe, "run", a.case, "--quiet", "--threads", str(a.threads), "--out", out]
            for s in sets:
                cmd += ["--set", s]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0:
                print(f"ab_runs: {' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()[-300:]}", file=sys.stderr)
                sys.exit(1)
            with open(os.path.join(out, "summary.json")) as f:
                rows[name].append(json.load(f))
    for name in names:
        rs = rows[name]
        walls = [s["wall_seconds"] for s in rs]
        phases = " ".join(f"{p} {min(s['phase_seconds'][p] for s in rs):.3f}" for p in PHASES)
        print(f"{name:24s} n={len(rs)} wall min {min(walls):.2f} s median {statistics.median(walls):.2f} s  "
              f"us/particle-step min {min(s['us_per_particle_step'] for s in rs):.3f}  "
              f"iterations {rs[0]['mean_ppe_iterations']:.2f} | {phases}")


if __name__ == "__main__":
    main()
