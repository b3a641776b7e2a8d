#!/usr/bin/python3
"""The dam break's far-wall pressure gauges (cases/dam_break.toml, probes p_wall_*): the first
impact peak, its time, and the oscillation after it, for each run; optionally the histories.

usage: scripts/wall_pressure.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--gauges p_wall_005,p_wall_025]
                                [--window 0.001] [--plot FIG.png]

A RUN_DIR that is an ensemble (`scour ensemble`'s output: a members/ folder) gives one row per
gauge over its completed members: each quantity's mean ± 95 % confidence interval (Student t)
and, in brackets, its standard deviation: one run's peak is one draw from a spread (seeds and
a 0.01 l0 jitter move it by 11-17 % at 5 mm) about as wide as the difference between two
spacings. The plot draws the ensemble's first member.

Runs should sample at 5 kHz or more (--set output.series_interval=0.0002). Per gauge:
  arrival   the first time the gauge reads more than 500 Pa (the front reaches its face);
  peak      the largest value of the gauge's mean over --window seconds (a transducer's
            response: 1 ms by default) within 0.1 s of the arrival, and its time;
  raw peak  the largest single sample in the same span;
  after     the RMS of the signal about its 10 ms moving mean from 0.1 to 0.25 s after the
            arrival, in % of the hydrostatic pressure of the initial column, rho g H (H = 0.4 m).
"""
import argparse
import csv
import math
import os

RHO_G_H = 1000.0 * 9.81 * 0.4


def series(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def moving_mean(v, n):
    out, s = [], 0.0
    for i, x in enumerate(v):
        s += x
        if i >= n:
            s -= v[i - n]
        out.append(s / min(i + 1, n))
    return out


def gauge(t, p, window):
    dt = t[1] - t[0]
    first = next((i for i, v in enumerate(p) if v > 500.0), None)
    if first is None:
        return None
    span = [i for i in range(first, len(t)) if t[i] <= t[first] + 0.1]
    q = moving_mean(p, max(1, round(window / dt)))
    ip = max(span, key=lambda i: q[i])
    ir = max(span, key=lambda i: p[i])
    slow = moving_mean(p, max(1, round(0.01 / dt)))
    late = [i for i in range(len(t)) if t[first] + 0.1 <= t[i] <= t[first] + 0.25]
    rms = math.sqrt(sum((p[i] - slow[i]) ** 2 for i in late) / len(late)) if late else float("nan")
    return dict(arrival=t[first], peak=q[ip], t_peak=t[ip], raw=p[ir], after=100.0 * rms / RHO_G_H)


# Two-sided 95 % Student t quantile for n - 1 degrees of freedom (n = 2..11), then the normal's.
T95 = {2: 12.706, 3: 4.303, 4: 3.182, 5: 2.776, 6: 2.571, 7: 2.447, 8: 2.365, 9: 2.306, 10: 2.262, 11: 2.228}


def members(path):
    """The completed members' directories of an ensemble, or None for a single run."""
    m = os.path.join(path, "members")
    if not os.path.isdir(m):
        return None
    return [os.path.join(m, d) for d in sorted(os.listdir(m))
            if os.path.exists(os.path.join(m, d, "summary.json"))]


def spread(values):
    """(mean, 95 % CI half-width, std) of a list of numbers."""
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, float("nan"), float("nan")
    std = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return mean, T95.get(n, 1.96) * std / math.sqrt(n), std


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--gauges", default="p_wall_005,p_wall_025,p_wall_075")
    ap.add_argument("--window", type=float, default=0.001)
    ap.add_argument("--plot")
    a = ap.parse_args()
    gauges = a.gauges.split(",")
    data = []
    print(f"| run | gauge | arrival (s) | peak, {1e3 * a.window:g} ms mean (Pa) | its time (s) | raw peak (Pa) | after, % of rho g H |")
    print("|---|---|---|---|---|---|---|")
    for spec in a.runs:
        label, path = spec.split("=", 1)
        ms = members(path)
        if ms is not None:
            if not ms:
                raise SystemExit(f"wall_pressure.py: {path}: an ensemble without completed members")
            runs = [series(m + "/series.csv") for m in ms]
            data.append((f"{label} (member 1 of {len(ms)})", runs[0]))
            for g in gauges:
                rs = [r for r in (gauge(s["time"], s[g], a.window) for s in runs) if r is not None]
                if not rs:
                    print(f"| {label} | {g} | never wet | | | | |")
                    continue
                cell = lambda k, f: "{} ± {} ({})".format(*(f.format(v) for v in spread([r[k] for r in rs])))
                print(f"| {label}, {len(rs)} members | {g} | {cell('arrival', '{:.4f}')} | {cell('peak', '{:.0f}')} | "
                      f"{cell('t_peak', '{:.4f}')} | {cell('raw', '{:.0f}')} | {cell('after', '{:.1f}')} |")
            continue
        s = series(path + "/series.csv")
        data.append((label, s))
        for g in gauges:
            r = gauge(s["time"], s[g], a.window)
            if r is None:
                print(f"| {label} | {g} | never wet | | | | |")
                continue
            print(f"| {label} | {g} | {r['arrival']:.4f} | {r['peak']:.0f} | {r['t_peak']:.4f} | {r['raw']:.0f} | {r['after']:.1f} |")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(len(gauges), 1, figsize=(8, 2.4 * len(gauges)), sharex=True, squeeze=False)
        for ax, g in zip(axes[:, 0], gauges):
            for label, s in data:
                dt = s["time"][1] - s["time"][0]
                ax.plot(s["time"], moving_mean(s[g], max(1, round(a.window / dt))), lw=0.9, label=label)
            ax.set_ylabel(f"{g} (Pa)")
            ax.grid(alpha=0.3)
        axes[0, 0].legend(fontsize=7, ncol=2)
        axes[-1, 0].set_xlabel("t (s)")
        axes[-1, 0].set_xlim(0.3, 0.7)
        fig.suptitle(f"far-wall gauges, {1e3 * a.window:g} ms means", fontsize=10)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=130)
        print(f"wrote {a.plot}")


if __name__ == "__main__":
    main()
