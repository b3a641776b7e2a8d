#!/usr/bin/python3
"""Performance benchmark suite: one command, five sections, one CSV each.

    /usr/bin/python3 bench/perf_suite.py [--quick] [--only phases,scaling,solvers,skips,output]
                                         [--threads-list 1,2] [--csv-dir DIR] [--list] [--no-plot]
                                         [--scaling-l0 0.005,0.0025,...] [--scaling-end T]

Every run is a child `scour run CASE --quiet --out out/perf/NAME --threads N --set ...`
(SCOUR_EXE=path picks the executable, default <repo>/build/app/scour). Its summary.json
gives steps, wall time, phase seconds, PPE iterations and particle counts; the suite adds the
child's peak resident memory (os.wait4, ru_maxrss, kB) and kB per particle (particles at
t = 0, walls and dummies included; the dry granular pile's summary counts the grains at the
end). ru_maxrss includes the high-water mark of the spawning process (the suite, about 14 MB:
it imports no numpy for that reason); rows at or below it have peak_rss_exact = 0. rss_growth_mib
is the run's own reading of its growth (summary.json "memory": resident memory at the end less
after its 100th step; 0 for dry runs, which write none). Sections:

  phases   per-phase seconds and shares of the wall time, µs per particle-step, PPE
           iterations, peak RSS: dam break l0 = 5 mm to 0.4 s, erodible dam break as shipped
           (10 mm, 1 s), seawall backwash at 10 mm in pickup and in dem mode, full 10 s
           (about 2-2.5 min each on 2 threads).                     -> perf_phases.csv
  scaling  dam break at l0 = 5, 2.5, 1.6, 1.1, 0.64 mm (about 4.5e3 .. 2.1e5 particles), the
           first 0.03 s (some tens of steps), threads 1 and 2, solvers cg-jacobi, cg-ssor, cg-amg:
           µs per particle-step, solve share, iterations, kB per particle, and the steady cost
           without the start-up (summary.json "steady": from a fifth of the simulated span on).
           --scaling-end sets the simulated time (e.g. 0.005 at 1e6 particles).
                                                                -> perf_scaling.csv
  solvers  cg-jacobi, cg-ssor, cg-ic, cholmod, cg-amg and auto end to end on the dam break at 5,
           2.5 and 1.6 mm (first 0.05 s), 2 threads; `fastest` marks the quickest of the five
           solvers of each size and thread count, `wall_vs_fastest` gives every run's time
           against it (auto's: how well the default chose).  -> perf_solvers.csv
  multigrid the seawall (pickup mode) at 10 mm (first 0.5 s) and 5 mm (first 0.15 s) with
           cg-amg as it is by default (W-cycle, over-corrected), with the V-cycle
           (solver.amg_cycle = v), with the earlier plain V-cycle (and
           solver.amg_overcorrection = 1) and, where the build has hypre, cg-hypre (one thread
           only: Debian's hypre has no OpenMP): solve seconds and iterations.
                                                                -> perf_multigrid.csv
  skips    dam break 5 mm with fluid.skip_inactive = false and true, seawall in pickup mode
           (DEM skipped), the dry granular pile (no fluid, no pressure solve): time and the
           summary's `skipped` list.                            -> perf_skips.csv
  output   seawall (10 mm, dem mode, first 1 s) at the default output intervals and with
           output.snapshot_interval = 1e6 (snapshots, and the checkpoints that go with them,
           nearly off): output phase share and wall-time difference; the issue requires
           snapshot writing below 5 % of the wall time at the default intervals.
                                                                -> perf_output.csv

Default thread counts: 2 for every section but scaling (1 and 2); --threads-list sets them
for all sections. --quick runs every section with very short simulated times (seawall phases
to 0.5 s, scaling on the two coarsest sizes only) to check the suite itself: its numbers are
not benchmarks, so its CSVs and figures go to out/perf/quick/ unless --csv-dir says otherwise.
--list prints the runs without starting them. After the runs, scripts/plot_perf.py draws
perf_scaling.png, perf_phases.png and perf_solvers.png from the CSVs (--no-plot: don't).

A run that exits non-zero is recorded (exit code and the last line it printed in `outcome`,
its numbers from summary.json if it wrote one) and the suite goes on, then exits 1. Keys
missing from a summary read as 0. Each CSV is rewritten after every run, so an interrupted
suite keeps the rows done so far; each run's output is in out/perf/NAME (log: NAME.log). The
column `load1` is the 1-minute load average when the run started: timings are only worth
comparing when it is below the core count. The full suite should take 30-60 min on the
project's 2-core machine (an estimate from partial runs); --only runs it in parts.
"""
import argparse, csv, json, os, re, resource, shutil, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXE = os.environ.get("SCOUR_EXE", os.path.join(ROOT, "build", "app", "scour"))
RUNS = os.path.join(ROOT, "out", "perf")
PHASES = ["grid", "explicit", "pnd", "assembly", "solve", "correction", "shifting", "erosion", "dem", "boundaries", "output"]
SECTIONS = ["phases", "scaling", "solvers", "multigrid", "skips", "output"]
DEFAULT_THREADS = {"phases": [2], "scaling": [1, 2], "solvers": [2], "multigrid": [1, 2], "skips": [2], "output": [2]}

# The columns every row starts with; a section adds its own after these.
COMMON = ["section", "label", "case", "spacing_m", "threads", "solver", "sets", "exit_code", "outcome", "exit",
          "sim_time", "steps", "particles", "particles_end", "wall_s", "wall_measured_s", "mean_step_ms",
          "us_per_particle_step", "mean_ppe_iterations", "peak_rss_kb", "kb_per_particle", "peak_rss_exact",
          "rss_floor_kb", "rss_growth_mib", "load1"]
PHASE_COLS = [f"{p}_s" for p in PHASES] + ["other_s"] + [f"{p}_share" for p in PHASES] + ["other_share"]


def num(d, *keys):
    """d[k0][k1]... as a float; 0 when missing or not a number (summaries differ by scene)."""
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return 0.0
        d = d[k]
    try:
        return float(d)
    except (TypeError, ValueError):
        return 0.0


def count(s, when):
    """All particles of summary["particles"][when] (every kind, walls and dummies included)."""
    c = s.get("particles", {}) if isinstance(s.get("particles"), dict) else {}
    c = c.get(when, {}) if isinstance(c.get(when), dict) else {}
    return sum(num(c, k) for k in c)


def case_default(case, table, key):
    """A value of the case file as shipped (for the spacing column), or '' if absent."""
    try:
        import tomllib
        with open(os.path.join(ROOT, "cases", case), "rb") as f:
            return tomllib.load(f).get(table, {}).get(key, "")
    except Exception:
        return ""


class Job:
    def __init__(self, section, label, case, sets, threads, extra=None):
        self.section, self.label, self.case, self.threads = section, label, case, threads
        self.sets = list(sets)
        self.extra = dict(extra or {})
        self.name = f"{section}_{label}_t{threads}"

    def setting(self, key, default=""):
        for s in reversed(self.sets):
            k, _, v = s.partition("=")
            if k == key:
                return v
        return default

    def argv(self, out):
        a = [EXE, "run", os.path.join(ROOT, "cases", self.case), "--quiet", "--out", out, "--threads", str(self.threads)]
        for s in self.sets:
            a += ["--set", s]
        return a


def run(job):
    """Run one job as a child process; return its CSV row (common and phase columns)."""
    out = os.path.join(RUNS, job.name)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(RUNS, exist_ok=True)
    log = out + ".log"
    row = {"section": job.section, "label": job.label, "case": job.case.rsplit(".", 1)[0],
           "spacing_m": job.setting("particles.spacing", case_default(job.case, "particles", "spacing")),
           "threads": job.threads, "sets": " ".join(job.sets), "load1": round(os.getloadavg()[0], 2)}
    row.update(job.extra)
    # ru_maxrss of a child is at least the peak RSS of the process it was spawned from: the
    # kernel folds the parent's high-water mark in at the exec (subprocess spawns with vfork).
    # The suite therefore imports no numpy (14 MB peak instead of 34 MB; scour itself starts
    # at about 18 MB) and records its own peak: a child at or below it is flagged inexact.
    floor = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.monotonic()
    ru = None
    try:
        with open(log, "w") as f:
            p = subprocess.Popen(job.argv(out), stdout=f, stderr=subprocess.STDOUT, cwd=ROOT)
            try:
                _, status, ru = os.wait4(p.pid, 0)
            except KeyboardInterrupt:  # the child got the SIGINT too: let it write its checkpoint
                os.waitpid(p.pid, 0)
                p.returncode = 130
                raise
            p.returncode = code = os.waitstatus_to_exitcode(status)
    except OSError as e:
        code, msg = -1, f"could not start {EXE}: {e}"
    else:
        msg = ""
        try:
            with open(log, errors="replace") as f:
                lines = [l.strip() for l in f if l.strip()]
            msg = lines[-1] if lines else ""
        except OSError:
            pass
    row["wall_measured_s"] = round(time.monotonic() - t0, 3)
    row["exit_code"] = code
    row["outcome"] = "ok" if code == 0 else (f"exit {code}: {msg}" if code > 0 else
                                             f"signal {-code}: {msg}" if code < -1 else msg)[:200]
    s = {}
    try:
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
    except (OSError, ValueError):
        pass
    n0, n1 = count(s, "start"), count(s, "end")
    steps, wall = num(s, "steps"), num(s, "wall_seconds")
    ups = num(s, "us_per_particle_step")  # 0 for dry granular runs, whose summary has none
    rss = ru.ru_maxrss if ru else 0
    row.update(solver=s.get("solver", "") if isinstance(s.get("solver", ""), str) else "",
               exit=s.get("exit", "no summary") if s else "no summary",
               sim_time=round(num(s, "sim_time"), 6), steps=int(steps), particles=int(n0), particles_end=int(n1),
               wall_s=round(wall, 3), mean_step_ms=round(num(s, "mean_step_ms"), 4), us_per_particle_step=round(ups, 4),
               mean_ppe_iterations=round(num(s, "mean_ppe_iterations"), 2), peak_rss_kb=rss,
               rss_floor_kb=floor, peak_rss_exact=int(rss > floor),
               kb_per_particle=round(rss / n0, 3) if n0 else 0,
               # the run's own reading (summary.json "memory"): resident memory at the end less after its 100th step
               rss_growth_mib=round(num(s, "memory", "growth_mib"), 3))
    if not row["solver"] and "solver.type" in " ".join(job.sets):
        row["solver"] = job.setting("solver.type")
    ph = {p: num(s, "phase_seconds", p) for p in PHASES}
    for p in PHASES:
        row[f"{p}_s"] = round(ph[p], 4)
        row[f"{p}_share"] = round(ph[p] / wall, 4) if wall else 0
    # The cost per particle-step split into the pressure solve and the rest of the step, and
    # the solve's cost per particle and iteration: what scaling with size reads.
    ps_count = ups and wall and wall / (ups * 1e-6)  # particle-steps
    if ps_count:
        row["solve_us_per_particle_step"] = round(1e6 * ph["solve"] / ps_count, 4)
        row["rest_us_per_particle_step"] = round(1e6 * (wall - ph["solve"]) / ps_count, 4)
        its = num(s, "mean_ppe_iterations")
        row["solve_ns_per_particle_iteration"] = round(1e9 * ph["solve"] / (ps_count * its), 3) if its else 0
    other = max(0.0, wall - sum(ph.values())) if s.get("phase_seconds") else 0.0
    row["other_s"], row["other_share"] = round(other, 4), round(other / wall, 4) if wall else 0
    sk = s.get("skipped", [])
    row["skipped"] = "; ".join(map(str, sk)) if isinstance(sk, list) else str(sk)
    m = re.search(r"(\d+) fixed particles a step on average", row["skipped"])
    row["skipped_particles_mean"] = int(m.group(1)) if m else 0
    row["snapshots"] = int(num(s, "snapshots"))
    # Pressure solves by the solver that gave them (auto: the one it chose), e.g. "cg-ssor 61".
    ps = s.get("ppe_solves", {})
    row["ppe_solves"] = "; ".join(f"{k} {v}" for k, v in ps.items()) if isinstance(ps, dict) else ""
    row["ppe_probes"] = int(num(s, "ppe_probes"))
    if job.section == "scaling":
        row.update(steady_cost(s))
    return row


class Table:
    """Prints one line per run (compact) and keeps the section's CSV up to date."""

    def __init__(self, path, cols, fields):
        self.path, self.cols, self.fields, self.rows = path, cols, fields, []
        print("  ".join(f"{c:>{w}}" for c, w in cols), flush=True)

    def add(self, row):
        self.rows.append(row)
        self.write()
        self.show(row)

    def show(self, row):
        cells = []
        for c, w in self.cols:
            v = row.get(c, "")
            if c.endswith("_share") and isinstance(v, (int, float)):
                v = f"{100 * v:.1f}%"
            elif isinstance(v, float):
                v = f"{v:.4g}"
            cells.append(f"{str(v)[:w]:>{w}}")
        line = "  ".join(cells)
        if row.get("exit_code", 0) != 0:
            line += "  " + row["outcome"]
        print(line, flush=True)

    def write(self):
        fields = list(self.fields) + [k for r in self.rows for k in r if k not in self.fields]
        fields = list(dict.fromkeys(fields))
        os.makedirs(os.path.dirname(self.path), exist_ok=True)
        tmp = self.path + ".tmp"
        with open(tmp, "w", newline="") as f:
            wr = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore", restval="")
            wr.writeheader()
            wr.writerows(self.rows)
        os.replace(tmp, self.path)


# ---- the sections: each returns its jobs, its printed columns, its CSV columns, and a finish step ----

def phases_jobs(a, threads):
    q = a.quick
    dam_end, ero_end, sw_end = ("0.1", "0.1", "0.5") if q else ("0.4", None, None)
    cases = [("dam_break_5mm", "dam_break.toml", ["particles.spacing=0.005", f"time.end={dam_end}"]),
             ("dam_break_erodible", "dam_break_erodible.toml", [f"time.end={ero_end}"] if ero_end else []),
             ("seawall_pickup_10mm", "seawall_backwash.toml",
              ["particles.spacing=0.01", "sediment.mode=pickup"] + ([f"time.end={sw_end}"] if sw_end else [])),
             ("seawall_dem_10mm", "seawall_backwash.toml",
              ["particles.spacing=0.01", "sediment.mode=dem"] + ([f"time.end={sw_end}"] if sw_end else []))]
    return [Job("phases", lab, case, sets, t) for t in threads for lab, case, sets in cases]


PHASES_COLS = [("label", 20), ("threads", 3), ("particles", 7), ("steps", 6), ("wall_s", 8),
               ("us_per_particle_step", 7), ("mean_ppe_iterations", 6), ("grid_share", 6), ("assembly_share", 6),
               ("solve_share", 6), ("erosion_share", 6), ("output_share", 6), ("other_share", 6), ("peak_rss_kb", 8)]

SCALING_L0 = [0.005, 0.0025, 0.0016, 0.0011, 0.00064]


def dam_break_job(section, l0, solver, end, threads):
    """A short dam break at spacing l0 with one solver, snapshots off."""
    sets = [f"particles.spacing={l0}", f"time.end={end}", f"solver.type={solver}", "output.snapshot_interval=1e6"]
    return Job(section, f"dam_break_{l0 * 1000:g}mm_{solver}", "dam_break.toml", sets, threads)


def steady_cost(s):
    """The run's cost per particle-step without its start-up (summary.json "steady": from the
    first step past a fifth of the simulated span to the end). The first steps of a run pay
    for its allocations (page faults on every buffer) and for a first pressure from rest; at
    1e6 particles they are most of a short run's time."""
    st = s.get("steady") if isinstance(s.get("steady"), dict) else {}
    if not st:
        return {}
    return {"steady_from_step": int(num(st, "from_step")), "steady_steps": int(num(st, "steps")),
            "steady_us_per_particle_step": round(num(st, "us_per_particle_step"), 4),
            "steady_ppe_iterations": round(num(st, "mean_ppe_iterations"), 2)}


def scaling_jobs(a, threads):
    l0s = SCALING_L0[:2] if a.quick else SCALING_L0
    if a.scaling_l0:
        l0s = a.scaling_l0
    end = a.scaling_end or ("0.005" if a.quick else "0.03")
    solvers = a.scaling_solvers or ["cg-jacobi", "cg-ssor", "cg-amg"]
    return [dam_break_job("scaling", l0, solver, end, t) for l0 in l0s for solver in solvers for t in threads]


SCALING_COLS = [("label", 26), ("threads", 3), ("particles", 7), ("steps", 5), ("wall_s", 8),
                ("us_per_particle_step", 7), ("steady_us_per_particle_step", 7), ("rest_us_per_particle_step", 7),
                ("solve_share", 6),
                ("mean_ppe_iterations", 6), ("peak_rss_kb", 8),
                ("kb_per_particle", 6)]

SOLVERS = ["cg-jacobi", "cg-ssor", "cg-ic", "cholmod", "cg-amg", "auto"]
SOLVER_L0 = [0.005, 0.0025, 0.0016]


def solvers_jobs(a, threads):
    l0s = SOLVER_L0[:2] if a.quick else SOLVER_L0
    end = "0.005" if a.quick else "0.05"
    return [dam_break_job("solvers", l0, solver, end, t) for l0 in l0s for t in threads for solver in SOLVERS]


SOLVERS_COLS = [("label", 26), ("threads", 3), ("particles", 7), ("steps", 5), ("wall_s", 8),
                ("us_per_particle_step", 7), ("solve_s", 8), ("mean_ppe_iterations", 6), ("peak_rss_kb", 8),
                ("ppe_solves", 22)]


def has_hypre():
    """Whether the binary was built with hypre (scour check refuses cg-hypre otherwise)."""
    r = subprocess.run([EXE, "check", os.path.join(ROOT, "cases", "dam_break.toml"), "--set", "solver.type=cg-hypre"],
                       capture_output=True, text=True)
    return r.returncode == 0


def multigrid_jobs(a, threads):
    """The seawall's pressure systems (10 mm: about 1.1e4 unknowns; 5 mm: 4.5e4) with our
    multigrid, plain and over-corrected, and with hypre's BoomerAMG, on one thread (Debian's
    hypre has no OpenMP) and on two for ours."""
    q = a.quick
    runs = [("10mm", "0.01", "0.05" if q else "0.5"), ("5mm", "0.005", "0.02" if q else "0.15")]
    variants = [("cg-amg", ["solver.type=cg-amg"]),
                ("cg-amg_v", ["solver.type=cg-amg", "solver.amg_cycle=v"]),
                ("cg-amg_v_plain", ["solver.type=cg-amg", "solver.amg_cycle=v", "solver.amg_overcorrection=1"])]
    if has_hypre():
        variants.append(("cg-hypre", ["solver.type=cg-hypre"]))
    jobs = []
    for size, l0, end in runs:
        for t in threads:
            for name, sets in variants:
                if name == "cg-hypre" and t != 1:
                    continue
                jobs.append(Job("multigrid", f"seawall_{size}_{name}", "seawall_backwash.toml",
                                [f"particles.spacing={l0}", "sediment.mode=pickup", f"time.end={end}",
                                 "output.snapshot_interval=1e6"] + sets, t))
    return jobs


MULTIGRID_COLS = [("label", 26), ("threads", 3), ("particles", 7), ("steps", 5), ("wall_s", 8),
                  ("solve_s", 8), ("mean_ppe_iterations", 6), ("solve_share", 6)]


def solvers_finish(table):
    """Mark the fastest solver (least wall time, successful runs only) of each size and thread count;
    auto, which runs one of the others, is given its time relative to that one but is never marked."""
    groups = {}
    for r in table.rows:
        r["fastest"] = 0
        if r["exit_code"] == 0 and r["wall_s"] > 0:
            groups.setdefault((r["spacing_m"], r["threads"]), []).append(r)
    print("fastest solver by size:")
    for (l0, t), rs in groups.items():
        concrete = [r for r in rs if r["solver"] != "auto"] or rs
        best = min(concrete, key=lambda r: r["wall_s"])
        best["fastest"] = 1
        for r in rs:
            r["wall_vs_fastest"] = round(r["wall_s"] / best["wall_s"], 3)
        print(f"  l0 = {l0} m ({best['particles']} particles), {t} threads: {best['solver']} "
              f"({best['wall_s']:.3g} s; " + ", ".join(f"{r['solver']} {r['wall_vs_fastest']:.2f}x" for r in rs) + ")")
    table.write()


def skips_jobs(a, threads):
    q = a.quick
    jobs = []
    for t in threads:
        for flag in ("false", "true"):
            jobs.append(Job("skips", f"dam_break_5mm_skip_{flag}", "dam_break.toml",
                            ["particles.spacing=0.005", f"time.end={'0.02' if q else '0.2'}",
                             f"fluid.skip_inactive={flag}"], t, {"skip_inactive": flag}))
        jobs.append(Job("skips", "seawall_pickup_10mm", "seawall_backwash.toml",
                        ["particles.spacing=0.01", "sediment.mode=pickup", f"time.end={'0.05' if q else '0.5'}"], t,
                        {"skip_inactive": "false"}))
        jobs.append(Job("skips", "granular_pile", "granular_pile.toml", ["time.end=0.5"] if q else [], t,
                        {"skip_inactive": ""}))
    return jobs


SKIPS_COLS = [("label", 26), ("threads", 3), ("particles", 7), ("steps", 7), ("wall_s", 8),
              ("us_per_particle_step", 7), ("solve_share", 6), ("skipped_particles_mean", 5), ("skipped", 60)]


def skips_finish(table):
    """Time of the skip_inactive = true dam break against the false one of the same thread count."""
    ref = {r["threads"]: r for r in table.rows if r["label"].endswith("skip_false") and r["exit_code"] == 0}
    for r in table.rows:
        b = ref.get(r["threads"])
        if r["label"].endswith("skip_true") and b and r["exit_code"] == 0 and r["wall_s"]:
            r["wall_vs_no_skip"] = round(r["wall_s"] / b["wall_s"], 3)
            print(f"  skip_inactive, {r['threads']} threads: {r['wall_s']:.3g} s against {b['wall_s']:.3g} s "
                  f"without ({r['wall_vs_no_skip']:.3f}x)")
    table.write()


def output_jobs(a, threads):
    end = "0.1" if a.quick else "1.0"
    base = ["particles.spacing=0.01", f"time.end={end}"]
    jobs = []
    for t in threads:
        jobs.append(Job("output", "seawall_default_output", "seawall_backwash.toml", base, t,
                        {"snapshot_interval": case_default("seawall_backwash.toml", "output", "snapshot_interval")}))
        jobs.append(Job("output", "seawall_snapshots_off", "seawall_backwash.toml",
                        base + ["output.snapshot_interval=1e6"], t, {"snapshot_interval": "1e6"}))
    return jobs


OUTPUT_COLS = [("label", 26), ("threads", 3), ("steps", 6), ("snapshots", 4), ("wall_s", 8), ("output_s", 7),
               ("output_share", 6), ("peak_rss_kb", 8)]


def output_finish(table):
    """Wall time saved with snapshots off, and whether output stays below 5 % of the wall time."""
    off = {r["threads"]: r for r in table.rows if r["label"] == "seawall_snapshots_off" and r["exit_code"] == 0}
    for r in table.rows:
        if r["label"] != "seawall_default_output" or r["exit_code"] != 0 or not r["wall_s"]:
            continue
        r["below_5pct"] = "yes" if r["output_share"] < 0.05 else "no"
        o = off.get(r["threads"])
        if o:
            r["wall_saved_s"] = round(r["wall_s"] - o["wall_s"], 3)
            r["wall_saved_share"] = round(r["wall_saved_s"] / r["wall_s"], 4)
        print(f"  {r['threads']} threads: output {100 * r['output_share']:.2f} % of the wall time at the default "
              f"intervals (< 5 %: {r['below_5pct']})" +
              (f"; snapshots off saves {r['wall_saved_s']:.3g} s ({100 * r['wall_saved_share']:.1f} %)" if o else ""))
    table.write()


SPEC = {  # name: (jobs, printed columns, section CSV columns, finish)
    "phases": (phases_jobs, PHASES_COLS, COMMON + PHASE_COLS + ["skipped"], None),
    "scaling": (scaling_jobs, SCALING_COLS, COMMON + ["solve_share", "solve_s", "solve_us_per_particle_step",
                                                      "rest_us_per_particle_step", "solve_ns_per_particle_iteration",
                                                      "steady_from_step", "steady_steps", "steady_us_per_particle_step",
                                                      "steady_ppe_iterations"]
                + PHASE_COLS, None),
    "solvers": (solvers_jobs, SOLVERS_COLS, COMMON + ["fastest", "wall_vs_fastest", "solve_s", "solve_share"] + PHASE_COLS,
                solvers_finish),
    "multigrid": (multigrid_jobs, MULTIGRID_COLS, COMMON + ["solve_s", "solve_share"] + PHASE_COLS, None),
    "skips": (skips_jobs, SKIPS_COLS, COMMON + ["skip_inactive", "skipped", "skipped_particles_mean", "wall_vs_no_skip",
                                                "solve_share"] + PHASE_COLS, skips_finish),
    "output": (output_jobs, OUTPUT_COLS, COMMON + ["snapshot_interval", "snapshots", "output_s", "output_share",
                                                   "below_5pct", "wall_saved_s", "wall_saved_share"] + PHASE_COLS,
               output_finish),
}


def show(path):
    """A path relative to the repository when it is inside it."""
    r = os.path.relpath(path, ROOT)
    return path if r.startswith("..") else r


def main():
    global RUNS
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="very short runs, to check the suite (not benchmarks)")
    ap.add_argument("--only", default="", help="comma-separated sections: " + ",".join(SECTIONS))
    ap.add_argument("--threads-list", default="", help="thread counts for every section, e.g. 1,2")
    ap.add_argument("--csv-dir", default="", help="where the CSVs and figures go (default docs/figures, "
                                                  "out/perf/quick with --quick)")
    ap.add_argument("--list", action="store_true", help="print the runs and exit")
    ap.add_argument("--no-plot", action="store_true", help="don't run scripts/plot_perf.py at the end")
    ap.add_argument("--scaling-l0", default="", help="spacings (m) of the scaling section, e.g. 0.005,0.0025 "
                                                     "(default " + ",".join(f"{l:g}" for l in SCALING_L0) + ")")
    ap.add_argument("--scaling-end", default="", help="simulated time (s) of each scaling run (default 0.03; "
                                                      "e.g. 0.001 for some tens of steps at 1e6 particles)")
    ap.add_argument("--scaling-solvers", default="", help="solvers of the scaling section, e.g. cg-ssor,cg-amg "
                                                          "(default cg-jacobi,cg-ssor,cg-amg)")
    a = ap.parse_args()
    if a.scaling_end:
        try:
            ok = float(a.scaling_end) > 0
        except ValueError:
            ok = False
        if not ok:
            ap.error("--scaling-end takes a positive time in seconds, e.g. 0.001")
    a.scaling_solvers = [v for v in a.scaling_solvers.split(",") if v]
    if any(v not in SOLVERS for v in a.scaling_solvers):
        ap.error("--scaling-solvers: choose from " + ",".join(SOLVERS))
    try:
        a.scaling_l0 = [float(v) for v in a.scaling_l0.split(",") if v]
    except ValueError:
        ap.error("--scaling-l0 takes spacings in metres, e.g. 0.005,0.0025")
    if any(not (v > 0) for v in a.scaling_l0):
        ap.error("--scaling-l0: spacings must be positive")
    only = [s for s in a.only.split(",") if s] or SECTIONS
    bad = [s for s in only if s not in SECTIONS]
    if bad:
        ap.error(f"unknown section {','.join(bad)} (choose from {','.join(SECTIONS)})")
    try:
        tl = [int(t) for t in a.threads_list.split(",") if t] if a.threads_list else None
    except ValueError:
        ap.error("--threads-list takes integers, e.g. 1,2")
    csv_dir = a.csv_dir or os.path.join(ROOT, *(("out", "perf", "quick") if a.quick else ("docs", "figures")))
    if a.quick:
        RUNS = os.path.join(RUNS, "quick")
    plan = [(sec, SPEC[sec][0](a, tl or DEFAULT_THREADS[sec])) for sec in only]
    if a.list:
        for sec, jobs in plan:
            print(f"[{sec}] -> {os.path.join(csv_dir, f'perf_{sec}.csv')}")
            for j in jobs:
                print("  " + " ".join(j.argv(os.path.join(RUNS, j.name))).replace(ROOT + os.sep, ""))
        return 0
    if not os.access(EXE, os.X_OK):
        print(f"perf_suite: no executable {EXE}: build first (bash scripts/build.sh) or set SCOUR_EXE", file=sys.stderr)
        return 1
    failed = 0
    for sec, jobs in plan:
        _, cols, fields, finish = SPEC[sec]
        path = os.path.join(csv_dir, f"perf_{sec}.csv")
        print(f"\n== {sec}: {len(jobs)} runs -> {show(path)}", flush=True)
        table = Table(path, cols, fields)
        for j in jobs:
            try:
                row = run(j)
            except KeyboardInterrupt:
                print(f"\nperf_suite: interrupted during {j.name}; {show(path)} keeps the rows "
                      "done so far", file=sys.stderr)
                return 130
            failed += row["exit_code"] != 0
            table.add(row)
        if finish:
            finish(table)
    if not a.no_plot:
        r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "plot_perf.py"), "--dir", csv_dir])
        if r.returncode != 0:
            print("perf_suite: plotting failed (the CSVs are written)", file=sys.stderr)
    print(f"\n{failed} run(s) failed (see `outcome` in the CSVs and out/perf/NAME.log)" if failed
          else "\nall runs completed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
