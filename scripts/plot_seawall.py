#!/usr/bin/python3
"""The reference paper's figures for the seawall backwash case (PAPER.md §5).

usage: scripts/plot_seawall.py RUN_DIR [--dem DEM_RUN_DIR] [--extra LABEL=RUN_DIR ...]
                               [--out docs/figures] [--times 1.1,2.1,...,9.1]

Writes, into --out:
  seawall_snapshots.png  particles coloured by kind at the paper's times, water velocity vectors
  seawall_discharge.png  q over the crest (probe q_crest) and the tailwater (tailwater_z,
                         tailwater_set) against time
  seawall_scour.png      maximum scour depth D_s(t) of RUN_DIR, from its bed.csv over
                         0 <= x <= 1.5 m, on the sand surface z_sand (solid: the probe
                         scour_depth_max of the case) and on the bed particles z_bed (dashed:
                         scour_depth_bed), labelled by its sediment.mode, and of the --dem run
                         and any --extra runs (e.g. other spacings), on one plot
  seawall_profiles.png   the hole's profile (z_sand solid, z_bed dashed) at 3, 5, 7 and 9 s
  seawall_picks.png      bed particles released by rule over time (shear, impact, slope check)
RUN_DIR alone is enough; the other runs are optional.
"""
import argparse, csv, os, re
import h5py
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

KIND_COLOURS = {0: "#444444", 1: "#aaaaaa", 2: "#1f77b4", 3: "#c8a24a"}
KIND_NAMES = {0: "wall surface", 1: "dummy wall", 2: "water", 3: "sediment"}


def series(run):
    with open(os.path.join(run, "series.csv")) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:] if r])
    return {h: data[:, i] for i, h in enumerate(head)}


def resolved(run, key):
    """A value of the run's case.toml (the case as run), by section and key."""
    sec, name = key.split(".")
    cur = None
    for line in open(os.path.join(run, "case.toml")):
        line = line.strip()
        m = re.match(r"^\[(\w+)\]$", line)
        if m:
            cur = m.group(1)
        elif cur == sec and line.startswith(name + " "):
            return line.split("=", 1)[1].split("#")[0].strip().strip('"').strip("'")
    return None


def label(run):
    return f"{resolved(run, 'sediment.mode')}, l0 = {1e3 * float(resolved(run, 'particles.spacing')):g} mm"


def snapshots(run, times, out):
    f = h5py.File(os.path.join(run, "particles.h5"), "r")
    names = sorted(f["snapshots"].keys())
    t_all = np.array([f["snapshots"][n].attrs["time"] for n in names])
    picks = [names[int(np.argmin(abs(t_all - t)))] for t in times if t <= t_all.max() + 1e-9]
    cols = 3
    rows = (len(picks) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 2.6 * rows), squeeze=False)
    size = 1.2 * (float(resolved(run, "particles.spacing")) / 0.01) ** 2  # marker ~ one spacing
    for ax in axes.flat:
        ax.set_visible(False)
    for ax, n in zip(axes.flat, picks):
        ax.set_visible(True)
        g = f["snapshots"][n]
        x, u, k = g["position"][:], g["velocity"][:], g["kind"][:]
        for kind, c in KIND_COLOURS.items():
            m = k == kind
            if m.any():
                ax.scatter(x[m, 0], x[m, 1], s=size, c=c, label=KIND_NAMES[kind], linewidths=0)
        w = np.flatnonzero(k == 2)[::12]  # one vector in twelve water particles
        ax.quiver(x[w, 0], x[w, 1], u[w, 0], u[w, 1], color="#d62728", scale=40, width=0.0012)
        ax.set_title(f"t = {g.attrs['time']:.1f} s", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(-0.6, 2.4)
        ax.set_ylim(-0.27, 0.75)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(markerscale=12, fontsize=6, loc="lower left")
    fig.suptitle(f"seawall backwash ({label(run)}): particles by kind, water velocity (red, 1 m/s = 0.025 m)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "seawall_snapshots.png"), dpi=130)


def discharge(run, out):
    s = series(run)
    fig, (a, b) = plt.subplots(2, 1, figsize=(6.5, 5), sharex=True)
    a.plot(s["time"], s["q_crest"], lw=0.6, label="q_crest (series)")
    win = max(1, int(round(0.5 / max(np.median(np.diff(s["time"])), 1e-9))))
    a.plot(s["time"], np.convolve(s["q_crest"], np.ones(win) / win, mode="same"), lw=1.5, label="0.5 s running mean")
    a.axhline(0.033, color="k", ls="--", lw=0.8, label="q = 0.033 m²/s (paper)")
    a.set_ylabel("q over the crest (m²/s)")
    a.legend(fontsize=7)
    b.plot(s["time"], s["tailwater_z"], label="tailwater_z (x = 1 m)")
    if "tailwater_set" in s:
        b.plot(s["time"], s["tailwater_set"], "--", label="prescribed level at the outflow")
    b.set_xlabel("t (s)")
    b.set_ylabel("level (m above the toe)")
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "seawall_discharge.png"), dpi=130)


def scour_depth_from_bed(run, column="z_sand", xmin=0.0, xmax=1.5):
    """D_s(t) = max over xmin <= x <= xmax of (initial profile - profile at t), from bed.csv;
    column z_sand (the sand surface, bed and resting sediment) or z_bed (the top of the bed
    particles)."""
    d = np.genfromtxt(os.path.join(run, "bed.csv"), delimiter=",", names=True)
    times = np.unique(d["time"])
    first = d["time"] == times[0]
    x0, z0 = d["x"][first], d[column][first]
    keep = (x0 >= xmin) & (x0 <= xmax)
    ds, where = [], []
    for t in times:
        z = d[column][d["time"] == t]
        dz = (z0 - z)[keep]
        k = int(np.argmax(dz))
        ds.append(max(0.0, dz[k]))
        where.append(x0[keep][k])
    return times, np.array(ds), np.array(where)


def named(run):
    if "=" in run:  # LABEL=RUN_DIR
        name, run = run.rsplit("=", 1)
        return name, run
    return label(run), run


def scour(runs, out):
    """D_s(t) of every run on the sand surface (solid) and on the bed particles (dashed)."""
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    for k, r in enumerate(runs):
        name, run = named(r)
        colour = f"C{k}"
        t, ds, _ = scour_depth_from_bed(run, "z_sand")
        ax.plot(t, ds, color=colour, label=f"{name}: sand surface")
        t, db, _ = scour_depth_from_bed(run, "z_bed")
        ax.plot(t, db, color=colour, ls="--", lw=0.9, label=f"{name}: bed particles")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("max scour depth D_s (m)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "seawall_scour.png"), dpi=130)


def profiles(runs, out, times=(3.0, 5.0, 7.0, 9.0), xmax=1.2):
    """The hole's profile at the given times: sand surface (solid), bed particles (dashed)."""
    fig, axes = plt.subplots(len(times), 1, figsize=(6.5, 1.6 * len(times) + 0.6), sharex=True)
    for ax, t in zip(axes, times):
        for k, r in enumerate(runs):
            name, run = named(r)
            d = np.genfromtxt(os.path.join(run, "bed.csv"), delimiter=",", names=True)
            ts = np.unique(d["time"])
            tt = ts[int(np.argmin(abs(ts - t)))]
            m = (d["time"] == tt) & (d["x"] <= xmax)
            if k == 0:
                m0 = (d["time"] == ts[0]) & (d["x"] <= xmax)
                ax.plot(d["x"][m0], d["z_sand"][m0], color="0.6", lw=0.8, label="initial")
            ax.plot(d["x"][m], d["z_sand"][m], color=f"C{k}", label=f"{name}: sand surface")
            ax.plot(d["x"][m], d["z_bed"][m], color=f"C{k}", ls="--", lw=0.8, label=f"{name}: bed particles")
        ax.set_ylabel("z (m)")
        ax.text(0.01, 0.08, f"t = {t:g} s", transform=ax.transAxes, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6, ncol=2)
    axes[-1].set_xlabel("x (m, from the wall's foot)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "seawall_profiles.png"), dpi=130)


def picks(runs, out):
    """Cumulative picks by rule: shear (9), impact (11), slope check."""
    fig, ax = plt.subplots(figsize=(6.5, 3.2))
    styles = {"n_pick_shear": "-", "n_pick_impact": ":", "n_pick_slump": "--"}
    for k, r in enumerate(runs):
        name, run = named(r)
        s = series(run)
        for col, ls in styles.items():
            if col in s:
                ax.plot(s["time"], s[col], color=f"C{k}", ls=ls, label=f"{name}: {col[7:]}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("bed particles released")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "seawall_picks.png"), dpi=130)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--dem", help="a run of the same case with sediment.mode = dem")
    ap.add_argument("--extra", action="append", default=[], help="more runs for the D_s plot")
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--times", default="1.1,2.1,3.1,4.1,5.1,6.1,7.1,8.1,9.1")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    snapshots(a.run, [float(t) for t in a.times.split(",")], a.out)
    discharge(a.run, a.out)
    runs = [a.run] + ([a.dem] if a.dem else []) + a.extra
    scour(runs, a.out)
    profiles(runs, a.out)
    picks(runs, a.out)


if __name__ == "__main__":
    main()
