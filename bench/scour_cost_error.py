#!/usr/bin/python3
"""Run time against error for the scour depth: what each particle spacing buys, per sediment mode.

usage: bench/scour_cost_error.py LABEL:MODE:SPACING_MM=DIR [...] [--list FILE.toml|FILE.json]
                                 [--probe scour_depth_max] [--csv FILE.csv] [--png FIG.png]

Every DIR is the output of one `scour ensemble` of one case (its summary.json, ensemble.csv
and members/NNN/ run directories); nothing is run. --list reads the same specs from a file,
TOML `[[ensemble]]` tables or a JSON list of objects, with keys label, mode, spacing_mm, dir.
A MODE written MODE+VARIANT (pickup+accurate: another fluid preset) is set against the
finest plain MODE ensemble and drawn in its panel as points of its own.

Per ensemble it reports: members completed; the mean wall time of a member and the mean
thread-seconds of a member (wall x the member's mean thread count, so that runs on different
thread counts compare); the µs per particle-step (a load indicator: it should not grow much
with the spacing); the probe's final value as mean, std and 95 % half-width (Student t on
n - 1 degrees of freedom, taken from summary.json and checked against the members' own final
values); the peak of the mean series (ensemble.csv); and, against the finest spacing of the
same mode (the reference), the distance |mean - reference mean|, that relative to the
reference mean, and whether the reference mean lies inside this ensemble's interval.

The reference's distance to itself is 0 by construction and the reference is itself not
converged: the distance is a lower bound on the error of a coarser spacing, not the error.

Wall times are only as clean as the machine they ran on: a member resumed from a checkpoint
keeps the wall clock of its first part (the script checks each member's series.csv for a
clock that restarted and adds the lost part), but not the load of other work on the machine.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

try:
    from scipy.stats import t as _student_t
except ImportError:  # scipy is optional: the two-sided 95 % points for small n
    _student_t = None
_T975 = {1: 12.7062, 2: 4.3027, 3: 3.1824, 4: 2.7764, 5: 2.5706, 6: 2.4469, 7: 2.3646, 8: 2.3060,
         9: 2.2622, 10: 2.2281, 15: 2.1314, 20: 2.0860, 30: 2.0423}


def t975(dof):
    if _student_t is not None:
        return float(_student_t.ppf(0.975, dof))
    known = [k for k in sorted(_T975) if k <= dof]
    return _T975[known[-1]] if dof < 30 else 1.96 + 2.5 / dof  # at or above the true value


def read_specs(a):
    out = []
    for spec in a.runs:
        left, d = spec.split("=", 1)
        parts = left.rsplit(":", 2)
        if len(parts) != 3:
            sys.exit(f"scour_cost_error: '{spec}' is not LABEL:MODE:SPACING_MM=DIR")
        out.append({"label": parts[0], "mode": parts[1], "spacing_mm": float(parts[2]), "dir": d})
    if a.list:
        with open(a.list, "rb") as f:
            if a.list.endswith(".toml"):
                import tomllib
                items = tomllib.load(f).get("ensemble", [])
            else:
                items = json.load(f)
        base = os.path.dirname(os.path.abspath(a.list))
        for it in items:
            out.append({"label": it["label"], "mode": it["mode"], "spacing_mm": float(it["spacing_mm"]),
                        "dir": os.path.join(base, os.path.expanduser(it["dir"]))})
    if not out:
        sys.exit("scour_cost_error: no ensembles given")
    return out


def csv_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def member_wall(mdir):
    """(wall s, mean threads, µs/particle-step, resumed?, clock restarted?) of one member run."""
    s = json.load(open(os.path.join(mdir, "summary.json")))
    wall = float(s["wall_seconds"])
    log = mdir + ".log"
    resumed = os.path.exists(log) and "interrupted" in open(log, errors="replace").read()
    # A resumed run that did not restore its wall clock shows a drop in series.csv's wall_s:
    # add the time each earlier segment had reached.
    restarted = False
    series = os.path.join(mdir, "series.csv")
    if os.path.exists(series):
        w = [float(r["wall_s"]) for r in csv_rows(series) if r.get("wall_s")]
        lost = sum(w[i - 1] for i in range(1, len(w)) if w[i] < w[i - 1])
        if lost > 0:
            restarted = True
            wall += lost
    threads = float(s.get("mean_threads", s.get("threads", 1)))
    return wall, threads, float(s.get("us_per_particle_step", "nan")), resumed, restarted


def reduce_ensemble(e, probe):
    d = e["dir"]
    s = json.load(open(os.path.join(d, "summary.json")))
    done = sorted(k for k, r in s["member_results"].items() if r["state"] == "completed")
    if len(done) < 2:
        sys.exit(f"scour_cost_error: {d}: fewer than two completed members")
    walls, threads, upps, resumed, restarted = [], [], [], 0, 0
    for k in done:
        w, th, u, res, rst = member_wall(os.path.join(d, "members", k))
        walls.append(w)
        threads.append(th)
        upps.append(u)
        resumed += res
        restarted += rst
    # The final values again from the members: the summary's reduction, checked.
    vals = [float(s["member_results"][k]["final"][probe]) for k in done]
    n = len(vals)
    mean = sum(vals) / n
    std = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1))
    ci_direct = t975(n - 1) * std / math.sqrt(n)
    f = s["final"][probe]
    for name, mine, theirs in (("mean", mean, f["mean"]), ("std", std, f["std"]), ("ci95", ci_direct, f["ci95"])):
        if abs(mine - theirs) > 1e-6 * max(1e-9, abs(theirs)) + 1e-12:
            print(f"scour_cost_error: {e['label']}: {probe} {name} {mine:.6g} from the members, "
                  f"{theirs:.6g} in summary.json", file=sys.stderr)
    ens = csv_rows(os.path.join(d, "ensemble.csv"))
    peak = max(ens, key=lambda r: float(r[probe + "_mean"]))
    return {
        "label": e["label"], "mode": e["mode"], "spacing_mm": e["spacing_mm"],
        "members": len(done), "members_run": s["members"],
        "wall_per_member_s": sum(walls) / n, "wall_min_s": min(walls), "wall_max_s": max(walls),
        "thread_s_per_member": sum(w * t for w, t in zip(walls, threads)) / n,
        "threads_per_member": sum(threads) / n,
        "us_per_particle_step": sum(upps) / n,
        "members_resumed": resumed, "members_clock_restarted": restarted,
        "ensemble_wall_s": float(s["wall_seconds"]),
        "final_mean_m": f["mean"], "final_std_m": f["std"], "final_ci95_m": f["ci95"],
        "final_ci95_direct_m": ci_direct,
        "peak_mean_m": float(peak[probe + "_mean"]), "peak_ci95_m": float(peak[probe + "_ci95"]),
        "peak_time_s": float(peak["time"]),
    }


def base(mode):
    """A mode written MODE+VARIANT (e.g. pickup+accurate, another fluid preset) is measured
    against the reference of MODE and drawn in MODE's panel, as points of its own."""
    return mode.split("+", 1)[0]


def against_reference(rows):
    for mode in dict.fromkeys(base(r["mode"]) for r in rows):
        plain = [r for r in rows if r["mode"] == mode]
        if not plain:
            sys.exit(f"scour_cost_error: mode {mode}: variants given but no plain {mode} ensemble to refer them to")
        ref = min(plain, key=lambda r: r["spacing_mm"])
        group = [r for r in rows if base(r["mode"]) == mode]
        for r in group:
            r["reference_mm"] = ref["spacing_mm"]
            r["is_reference"] = int(r is ref)
            r["dist_final_m"] = abs(r["final_mean_m"] - ref["final_mean_m"])
            r["dist_final_rel"] = r["dist_final_m"] / abs(ref["final_mean_m"]) if ref["final_mean_m"] else float("nan")
            r["dist_peak_m"] = abs(r["peak_mean_m"] - ref["peak_mean_m"])
            r["dist_peak_rel"] = r["dist_peak_m"] / abs(ref["peak_mean_m"]) if ref["peak_mean_m"] else float("nan")
            r["reference_inside_ci"] = "" if r is ref else int(r["dist_final_m"] <= r["final_ci95_m"])
    return rows


COLUMNS = ["mode", "spacing_mm", "label", "members", "members_run", "wall_per_member_s", "wall_min_s",
           "wall_max_s", "thread_s_per_member", "threads_per_member", "us_per_particle_step",
           "members_resumed", "members_clock_restarted", "ensemble_wall_s", "final_mean_m", "final_std_m",
           "final_ci95_m", "final_ci95_direct_m", "peak_mean_m", "peak_ci95_m", "peak_time_s", "reference_mm",
           "is_reference", "dist_final_m", "dist_final_rel", "dist_peak_m", "dist_peak_rel",
           "reference_inside_ci"]


def write_csv(rows, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([f"{r[c]:.6g}" if isinstance(r[c], float) else r[c] for c in COLUMNS])


def print_table(rows):
    ref = {base(r["mode"]): r["spacing_mm"] for r in rows if r["is_reference"]}
    fine = " / ".join(sorted({f"{v:g} mm" for v in ref.values()}))
    print(f"| mode | spacing | members | wall per member (s) | µs / particle-step | final D_s (m): mean ± 95 % "
          f"| \\|mean − {fine} mean\\| (m) | relative to {fine} | {fine} mean inside the interval "
          f"| peak of the mean (m), relative to {fine} |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        first = r["is_reference"]
        print(f"| {r['mode']} | {r['spacing_mm']:g} mm | {r['members']} | {r['wall_per_member_s']:.0f} "
              f"| {r['us_per_particle_step']:.2f} | {r['final_mean_m']:.3f} ± {r['final_ci95_m']:.3f} "
              f"| {'reference' if first else format(r['dist_final_m'], '.3f')} "
              f"| {'—' if first else format(100 * r['dist_final_rel'], '.0f') + ' %'} "
              f"| {'—' if first else ('yes' if r['reference_inside_ci'] else 'no')} "
              f"| {r['peak_mean_m']:.3f}{'' if first else ', ' + format(100 * r['dist_peak_rel'], '.0f') + ' %'} |")


def plot(rows, path, probe, note):
    modes = list(dict.fromkeys(base(r["mode"]) for r in rows))
    fig, axes = plt.subplots(1, len(modes), figsize=(6.0 * len(modes), 4.4), squeeze=False, sharey=True)
    for ax, mode in zip(axes[0], modes):
        for k, variant in enumerate(dict.fromkeys(r["mode"] for r in rows if base(r["mode"]) == mode and r["mode"] != mode)):
            vr = [r for r in rows if r["mode"] == variant]
            name = variant.split("+", 1)[1]
            ax.plot([r["wall_per_member_s"] for r in vr], [r["final_ci95_m"] for r in vr], "D", color="C0", mfc="none",
                    label=f"{name}: 95 % half-width", markersize=7)
            ax.plot([r["wall_per_member_s"] for r in vr], [r["dist_final_m"] for r in vr], "D", color="C3", mfc="none",
                    label=f"{name}: |mean − finest mean|", markersize=7)
            for r in vr:
                ax.annotate(f"{name} {r['spacing_mm']:g} mm", (r["wall_per_member_s"], r["final_ci95_m"]),
                            textcoords="offset points", xytext=(6, -3), fontsize=7, color="C0")
        group = sorted((r for r in rows if r["mode"] == mode), key=lambda r: r["wall_per_member_s"])
        x = [r["wall_per_member_s"] for r in rows if base(r["mode"]) == mode]
        ax.plot([r["wall_per_member_s"] for r in group], [r["final_ci95_m"] for r in group], "o-", color="C0",
                label="95 % half-width of the mean")
        coarse = [r for r in group if not r["is_reference"]]
        ax.plot([r["wall_per_member_s"] for r in coarse], [r["dist_final_m"] for r in coarse], "s--",
                color="C3", label="|mean − finest mean|")
        for r in group:
            if r["is_reference"]:  # its distance to itself is 0 by construction: an open marker on the axis
                ax.plot(r["wall_per_member_s"], 0.0, "s", mfc="none", color="C3", clip_on=False)
                ax.annotate("reference\n(0 by construction)", (r["wall_per_member_s"], 0.0), textcoords="offset points",
                            xytext=(-6, 8), ha="right", fontsize=7, color="C3")
            # the upper of a spacing's two points is labelled above it, the lower one below
            up, down = (5, 5), (5, -11)
            ci_up = r["is_reference"] or r["final_ci95_m"] >= r["dist_final_m"]
            tag = f"{r['spacing_mm']:g} mm, n={r['members']}"
            ax.annotate(tag, (r["wall_per_member_s"], r["final_ci95_m"]), textcoords="offset points",
                        xytext=up if ci_up else down, fontsize=8)
            if not r["is_reference"]:
                ax.annotate(f"{r['spacing_mm']:g} mm", (r["wall_per_member_s"], r["dist_final_m"]),
                            textcoords="offset points", xytext=down if ci_up else up, fontsize=7, color="C3")
        ax.set_xscale("log")
        ax.set_xlim(min(x) / 1.6, max(x) * 1.8)
        ax.set_ylim(bottom=0.0)
        ax.set_title(f"{mode}: final {probe}, reference {group[0]['reference_mm']:g} mm")
        ax.set_xlabel("wall time per member (s, log)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(loc="best", fontsize=7)
    axes[0][0].set_ylabel("m")
    if note:
        fig.text(0.5, 0.01, note, ha="center", fontsize=7.5)
    fig.tight_layout(rect=(0, 0.05 if note else 0, 1, 1))
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", metavar="LABEL:MODE:SPACING_MM=DIR")
    ap.add_argument("--list", help="TOML ([[ensemble]] label, mode, spacing_mm, dir) or JSON list of the same")
    ap.add_argument("--probe", default="scour_depth_max")
    ap.add_argument("--csv", default="docs/figures/scour_cost_error.csv")
    ap.add_argument("--png", default="docs/figures/scour_cost_error.png")
    ap.add_argument("--note", default="wall time: one thread a member, two members at a time on two cores "
                    "(a shared machine)", help="a line under the figure on how the wall times were taken")
    a = ap.parse_args()
    rows = against_reference([reduce_ensemble(e, a.probe) for e in read_specs(a)])
    order = list(dict.fromkeys(base(r["mode"]) for r in rows))  # modes in the order given, coarse to fine
    rows.sort(key=lambda r: (order.index(base(r["mode"])), -r["spacing_mm"], r["mode"] != base(r["mode"])))
    for r in rows:
        if r["members_resumed"]:
            print(f"scour_cost_error: {r['label']}: {r['members_resumed']} member(s) resumed; "
                  f"{r['members_clock_restarted']} with a wall clock that restarted (corrected)"
                  + (f"; the ensemble's own wall time ({r['ensemble_wall_s']:.0f} s) is shorter than a member's "
                     "and covers only the resumed part" if r["ensemble_wall_s"] < r["wall_max_s"] else ""),
                  file=sys.stderr)
    write_csv(rows, a.csv)
    if a.png:
        plot(rows, a.png, a.probe, a.note)
    print_table(rows)


if __name__ == "__main__":
    main()
