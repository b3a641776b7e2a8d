#!/bin/sh
# The erosion windows on a clock: the pick totals of the erodible dam break (1 s) as seeded
# ensembles (case.seed = 1..N, particles.jitter = 0.01) at the default time.courant (0.2) and
# at half of it, with time windows (erosion.window = time) and step windows (= steps).
# Usage: bench/erosion_clock.sh [BUILD_DIR] [OUT_DIR] [MEMBERS]
# Prints one row per ensemble: picks mean, 95% CI half-width, sd, min, max, and the steps.
set -eu
build=${1:-build}
out=${2:-/tmp/erosion_clock}
n=${3:-12}
case_file=$(dirname "$0")/../cases/dam_break_erodible.toml
for window in time steps; do
  for courant in 0.2 0.1; do
    dir=$out/${window}_c$courant
    rm -rf "$dir"
    OMP_NUM_THREADS=1 "$build/app/scour" ensemble "$case_file" -n "$n" --jobs 1 --quiet --out "$dir" \
      --set erosion.window=$window --set time.courant=$courant
  done
done
/usr/bin/python3 - "$out" "$n" <<'PY'
import csv, glob, math, os, statistics as st, sys
out, n = sys.argv[1], int(sys.argv[2])
t95 = {2: 12.71, 3: 4.30, 4: 3.18, 5: 2.78, 6: 2.57, 7: 2.45, 8: 2.36, 9: 2.31, 10: 2.26, 11: 2.23, 12: 2.20,
       16: 2.13, 20: 2.09, 24: 2.07, 32: 2.04}
rows = {}
for d in sorted(glob.glob(os.path.join(out, '*_c*'))):
    picks, steps = [], []
    for s in sorted(glob.glob(os.path.join(d, 'members', '*', 'series.csv'))):
        last = list(csv.DictReader(open(s)))[-1]
        picks.append(int(last['n_pick_shear']) + int(last['n_pick_impact']))
        steps.append(int(last['step']))
    m, sd = st.mean(picks), st.stdev(picks)
    ci = t95.get(len(picks), 2.0) * sd / math.sqrt(len(picks))
    rows[os.path.basename(d)] = (m, ci, sd)
    print(f"{os.path.basename(d):12s} n={len(picks)} picks {m:6.1f} +- {ci:4.1f} (sd {sd:4.1f}, {min(picks)}..{max(picks)})"
          f"  steps {st.mean(steps):6.0f}  picks: {' '.join(map(str, picks))}")
for w in ('time', 'steps'):
    a, b = rows.get(f'{w}_c0.2'), rows.get(f'{w}_c0.1')
    if a and b:
        d = b[0] - a[0]
        print(f"{w:5s}: half courant changes the mean by {d:+.1f} picks; 95% CI of the difference "
              f"+-{1.96 * math.sqrt(a[2]**2 / n + b[2]**2 / n):.1f}")
PY
