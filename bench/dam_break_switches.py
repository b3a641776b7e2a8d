#!/usr/bin/python3
"""The parts of the fluid presets one at a time on the dam break (cases/dam_break.toml,
l0 = 5 mm by default, to 0.45 s with snapshots every 0.01 s), one run after another on one
thread. Prints a markdown table: the RMS front error against Martin & Moyce raw and with the
gate shift T + 0.175 (scripts/dam_break_front.py), max E/E0 and E(end)/E0, the column height
at the upstream wall over 2a at T = 2 and 4, and its RMS difference from the paper run's
(scripts/dam_break_energy.py).

    SCOUR_EXE=build/app/scour /usr/bin/python3 bench/dam_break_switches.py [--spacing 0.005] [--only a,b] [--out DIR]

--only names the variants to run besides `paper` (always first: the column's yardstick), split
on ";" when the list holds one (variant names hold commas), else on ",".

Run directories go to DIR/NAME (default out/dam_break_switches).
"""
import argparse, math, os, subprocess, sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from dam_break_front import front_error  # noqa: E402
from dam_break_energy import column, energies  # noqa: E402

EXE = os.environ.get("SCOUR_EXE", os.path.join(ROOT, "build", "app", "scour"))
P, A = "fluid.scheme=paper", "fluid.scheme=accurate"
VARIANTS = {  # the first is the reference of the column-height difference
    "paper": [P],
    "paper + GC": [P, "fluid.gradient_correction=true"],
    "paper + GC + limiter": [P, "fluid.gradient_correction=true", "fluid.gradient_correction_limiter=true"],
    "paper + GC (paper difference)": [P, "fluid.gradient_correction=true", "fluid.gradient=paper"],
    "paper + shifting": [P, "fluid.shifting=fickian"],
    "paper + γ 0.1": [P, "fluid.source_relaxation=0.1"],
    "accurate without its limiter": [A, "fluid.gradient_correction_limiter=false"],
    "accurate without limiter, cmps": [A, "fluid.gradient_correction_limiter=false", "fluid.gradient=cmps"],
    "accurate without limiter, pnd+count surface": [A, "fluid.gradient_correction_limiter=false",
                                                    "fluid.surface_detection=pnd+count"],
    "accurate without limiter, no collision": [A, "fluid.gradient_correction_limiter=false", "fluid.collision=false"],
    "accurate without GC": [A, "fluid.gradient_correction=false"],
    "accurate without shifting": [A, "fluid.shifting=none"],
    "accurate with γ 0.2": [A, "fluid.source_relaxation=0.2"],
    "accurate": [A],
    "accurate, Courant 0.1": [A, "time.courant=0.1"],
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spacing", type=float, default=0.005)
    ap.add_argument("--only", default="")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "dam_break_switches"))
    a = ap.parse_args()
    names = list(VARIANTS)
    if a.only:
        wanted = a.only.split(";" if ";" in a.only else ",")
        unknown = [w for w in wanted if w not in VARIANTS]
        if unknown:
            sys.exit(f"dam_break_switches.py: --only: no variant named {unknown[0]!r}")
        names = [names[0]] + [n for n in names[1:] if n in wanted]
    print("| variant | front raw | front T + 0.175 | max E/E0 | E(0.45 s)/E0 | column h/2a at T = 2, 4 | RMS column h/2a − paper's |")
    print("|---|---|---|---|---|---|---|")
    ref = None
    for name in names:
        out = os.path.join(a.out, name.replace(" ", "_").replace(",", "").replace("+", "p").replace("γ", "g"))
        subprocess.run(["rm", "-rf", out])
        args = [EXE, "run", os.path.join(ROOT, "cases", "dam_break.toml"), "--quiet", "--threads", "1", "--out", out]
        for s in VARIANTS[name] + [f"particles.spacing={a.spacing}", "time.end=0.45", "output.snapshot_interval=0.01"]:
            args += ["--set", s]
        r = subprocess.run(args, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        if r.returncode != 0:
            print(f"| {name} | exit {r.returncode} | | | | | |")
            continue
        raw, shifted = front_error(out, 0.0)[0], front_error(out, 0.175)[0]
        e = energies(out)
        T, H = column(out)
        if ref is None:
            ref = (T, H)
        ok = T <= min(4.0, ref[0][-1])
        d = H[ok] - np.interp(T[ok], *ref)
        print(f"| {name} | {100 * raw:.1f} % | {100 * shifted:.1f} % | {e[1:].max() / e[0]:.4f} | {e[-1] / e[0]:.3f} | "
              f"{np.interp(2, T, H):.3f}, {np.interp(4, T, H):.3f} | {math.sqrt(np.mean(d ** 2)):.4f} |", flush=True)


if __name__ == "__main__":
    main()
