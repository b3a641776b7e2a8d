#include "run.hpp"

#include "dry_run.hpp"
#include "output_clock.hpp"
#include "thread_governor.hpp"

#include "scour/coupling/simulation.hpp"
#include "scour/io/series.hpp"
#include "scour/io/snapshot.hpp"
#include "scour/scene/build.hpp"

#include <omp.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>

namespace scour::app {

// Nothing the user already has is lost: an existing output directory becomes DIR.1 (or the
// first free DIR.N), and the new run gets a fresh DIR.
void prepare_output(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(out) && !fs::is_empty(out)) {
    fs::path prev;
    for (int k = 1;; ++k) {
      prev = out.string() + "." + std::to_string(k);
      if (!fs::exists(prev)) break;
    }
    fs::rename(out, prev, ec);
    if (ec) throw io::IoError(out.string() + ": cannot move the previous output aside (" + ec.message() + ")");
    std::fprintf(stderr, "scour: previous output moved to %s\n", prev.c_str());
  }
  fs::create_directories(out, ec);
  if (ec) throw io::IoError(out.string() + ": cannot create the output directory (" + ec.message() + ")");
}

namespace {

using Clock = std::chrono::steady_clock;

// The one piece of global state: a signal handler can only set a flag of this type
// (set by SIGINT/SIGTERM, read by the step loop, which then checkpoints and exits 130).
volatile std::sig_atomic_t g_stop_requested = 0;
extern "C" void on_signal(int) { g_stop_requested = 1; }


template <int D>
void fill_frame(const fluid::Particles<D>& p, double t, io::Frame& f) {
  const std::size_t n = p.size();
  f.resize(n);
  f.time = t;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      f.position[3 * i + static_cast<std::size_t>(k)] = k < D ? p.position[i][k] : 0.0;
      f.velocity[3 * i + static_cast<std::size_t>(k)] = k < D ? p.velocity[i][k] : 0.0;
    }
    f.pressure[i] = p.pressure[i];
    f.kind[i] = static_cast<std::int8_t>(p.kind[i]);
    f.id[i] = p.id[i];
  }
}

io::JsonObject counts_json(const coupling::Counts& c) {
  io::JsonObject o;
  o.set("water", c.water).set("sediment", c.sediment).set("bed", c.bed).set("wall", c.wall).set("dummy", c.dummy);
  return o;
}

std::string format_duration(double s) {
  char b[32];
  if (!std::isfinite(s) || s < 0) return "--";
  if (s < 60) std::snprintf(b, sizeof b, "%.0fs", s);
  else if (s < 3600) std::snprintf(b, sizeof b, "%dm%02ds", int(s) / 60, int(s) % 60);
  else std::snprintf(b, sizeof b, "%dh%02dm", int(s) / 3600, (int(s) % 3600) / 60);
  return b;
}

template <int D>
int run_dim(const scene::Case& c, const RunOptions& opt) {
  fluid::Particles<D> initial = scene::build_particles<D>(c);
  coupling::SimulationConfig cfg;
  cfg.fluid = c.fluid;
  cfg.probes = c.probes;
  cfg.erosion_enabled = c.erosion_enabled;
  cfg.erosion_start = c.erosion_start;
  cfg.erosion = c.erosion;
  cfg.sediment_mode = c.sediment_mode;
  cfg.grains = c.grains;
  for (const auto& q : c.reference_bed) cfg.reference_bed.emplace_back(q[0], q[1]);
  cfg.inflows = c.inflows;
  cfg.outflows = c.outflows;
  cfg.time_end = c.time_end;
  coupling::Simulation<D> sim(cfg, std::move(initial));
  const coupling::Counts start_counts = sim.counts();
  const io::Archive* resume = opt.resume;
  if (resume) {
    try {
      sim.restore(*resume);
    } catch (const io::ArchiveError& e) {
      throw scene::CaseError((opt.out / "checkpoint.h5").string() + ": " + e.what());
    }
  } else {
    prepare_output(opt.out);
    io::write_text_atomic(opt.out / "case.toml", c.resolved_toml);
  }
  auto saved = [&](const char* name) { return static_cast<std::size_t>(resume->integer(name)); };
  io::SnapshotWriter snapshots = resume ? io::SnapshotWriter(opt.out, saved("out.snapshots")) : io::SnapshotWriter(opt.out);
  std::vector<std::string> columns{"time", "step", "dt", "n_water", "n_sediment", "n_bed", "wall_s"};
  for (const auto& p : c.probes) columns.push_back(p.name);
  for (const char* extra : {"n_removed", "ppe_iterations", "ppe_residual", "n_surface", "dt_limit"})
    columns.push_back(extra);
  const coupling::ErosionModel* erosion = sim.erosion();
  if (erosion)
    for (const char* extra : {"n_pick_shear", "n_pick_impact", "n_removed_sediment"}) columns.push_back(extra);
  if (sim.has_inflow()) columns.push_back("n_generated");
  if (sim.has_outflow())
    for (const char* extra : {"n_outflow", "tailwater_set"}) columns.push_back(extra);
  const bool dem = sim.grains() != nullptr;
  if (dem) columns.push_back("n_resettled");
  std::unique_ptr<io::SeriesWriter> series_w =
      resume ? std::make_unique<io::SeriesWriter>(opt.out / "series.csv", columns, saved("out.series_rows"))
             : std::make_unique<io::SeriesWriter>(opt.out / "series.csv", columns);
  io::SeriesWriter& series = *series_w;
  // bed.csv: the bed surface profile at every snapshot time (CONTRACT.md).
  std::unique_ptr<io::SeriesWriter> bed_csv;
  const std::vector<std::string> bed_columns{"time", "x", "z_bed"};
  if (erosion)
    bed_csv = resume ? std::make_unique<io::SeriesWriter>(opt.out / "bed.csv", bed_columns, saved("out.bed_rows"))
                     : std::make_unique<io::SeriesWriter>(opt.out / "bed.csv", bed_columns);

  const auto t_wall0 = Clock::now();
  const double wall_before = resume ? resume->scalar("out.wall_seconds") : 0.0;  // of the run's earlier parts
  auto wall = [&] { return wall_before + std::chrono::duration<double>(Clock::now() - t_wall0).count(); };
  io::Frame frame;
  std::vector<double> row, probes;
  fluid::StepReport last{};
  auto write_row = [&] {
    const coupling::Counts k = sim.counts();
    row.assign({sim.time(), static_cast<double>(sim.steps()), last.dt, double(k.water), double(k.sediment),
                double(k.bed), wall()});
    sim.probe_values(probes);
    row.insert(row.end(), probes.begin(), probes.end());
    row.push_back(static_cast<double>(sim.removed()));
    row.push_back(last.solve.iterations);
    row.push_back(last.solve.residual);
    row.push_back(last.surface);
    row.push_back(static_cast<double>(sim.last_dt_limit()));
    if (erosion) {
      row.push_back(static_cast<double>(erosion->total_shear()));
      row.push_back(static_cast<double>(erosion->total_impact()));
      row.push_back(static_cast<double>(sim.removed_sediment()));
    }
    if (sim.has_inflow()) row.push_back(static_cast<double>(sim.generated()));
    if (sim.has_outflow()) {
      row.push_back(static_cast<double>(sim.outflow_removed()));
      row.push_back(sim.outflow_level());
    }
    if (dem) row.push_back(static_cast<double>(sim.total_resettled()));
    series.row(row);
  };
  double last_snapshot_time = resume ? resume->scalar("out.last_snapshot_time") : 0.0;
  auto write_snapshot = [&] {
    fill_frame<D>(sim.particles(), sim.time(), frame);
    last_snapshot_time = sim.time();
    snapshots.write(frame);
    if (!bed_csv) return;
    const auto x = erosion->bed().column_x();
    const auto z = sim.bed_z();
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double v[3] = {sim.time(), x[k], z[k]};
      bed_csv->row(v);
    }
  };

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  const double eps = 1e-12 * std::max(1.0, c.time_end);
  OutputClock snap_clock(c.output.snapshot_interval, c.time_end, eps);
  OutputClock series_clock(c.output.series_interval, c.time_end, eps);
  // Checkpoints never clip a step (the run is the same with or without them).
  OutputClock checkpoint_clock(c.output.checkpoint_interval > 0 ? c.output.checkpoint_interval : 1.0, c.time_end, eps);
  long total_iterations = 0;
  // Pressure solves by the solver that gave them (auto: the one it chose), in SolverType
  // order, and auto's probes.
  long ppe_solves[fluid::kConcreteSolverTypes] = {};
  long ppe_probes = 0;
  const std::string_view configured_solver = fluid::solver_type_name(c.fluid.solver.type);
  double particle_steps = 0;  // ∑ over steps of the particle count (the count changes in open cases)
  double output_seconds = 0;
  std::map<std::string, long> dt_limits;
  const fluid::DtLimit kLimits[] = {fluid::DtLimit::Courant, fluid::DtLimit::Viscous, fluid::DtLimit::Max};
  if (resume) {
    snap_clock.set_index(resume->integer("out.snapshot_clock"));
    series_clock.set_index(resume->integer("out.series_clock"));
    checkpoint_clock.set_index(resume->integer("out.checkpoint_clock"));
    total_iterations = resume->integer("out.total_iterations");
    if (resume->i64.count("out.ppe_solves")) {
      const auto& v = resume->i64_at("out.ppe_solves", fluid::kConcreteSolverTypes);
      std::copy(v.begin(), v.end(), ppe_solves);
      ppe_probes = resume->integer("out.ppe_probes");
    }
    particle_steps = resume->f64.count("out.particle_steps") ? resume->scalar("out.particle_steps")
                                                              : double(sim.steps()) * double(sim.particles().size());
    const auto& n = resume->i64_at("out.dt_limits", std::size(kLimits));
    for (std::size_t k = 0; k < std::size(kLimits); ++k)
      if (n[k] > 0) dt_limits[fluid::to_string(kLimits[k])] = n[k];
  } else {
    write_snapshot();
    write_row();
  }
  // The full state between two steps, and how much of the output it accounts for.
  long checkpoint_step = resume ? sim.steps() : -1;
  double checkpoint_wall = wall();  // when the last checkpoint was written (or this run began)
  std::size_t checkpoints = 0;
  auto write_checkpoint = [&] {
    if (sim.steps() == checkpoint_step) return;  // this state is the checkpoint already
    checkpoint_step = sim.steps();
    io::Archive a;
    a.text["format"] = "scour checkpoint";
    a.put_int("version", kCheckpointVersion);
    a.text["case"] = c.resolved_toml;
    sim.save(a);
    a.put_int("out.snapshots", static_cast<std::int64_t>(snapshots.count()));
    a.put_int("out.series_rows", static_cast<std::int64_t>(series.rows()));
    a.put_int("out.bed_rows", static_cast<std::int64_t>(bed_csv ? bed_csv->rows() : 0));
    a.put_int("out.snapshot_clock", snap_clock.index());
    a.put_int("out.series_clock", series_clock.index());
    a.put_int("out.checkpoint_clock", checkpoint_clock.index());
    a.put("out.last_snapshot_time", last_snapshot_time);
    a.put("out.wall_seconds", wall());
    a.put_int("out.total_iterations", total_iterations);
    a.i64["out.ppe_solves"] = std::vector<std::int64_t>(std::begin(ppe_solves), std::end(ppe_solves));
    a.put_int("out.ppe_probes", ppe_probes);
    a.put("out.particle_steps", particle_steps);
    std::vector<std::int64_t> n;
    for (auto l : kLimits) {
      const auto it = dt_limits.find(fluid::to_string(l));
      n.push_back(it == dt_limits.end() ? 0 : it->second);
    }
    a.i64["out.dt_limits"] = n;
    a.put_int("out.threads", omp_get_max_threads());
    io::write_archive(opt.out / "checkpoint.h5", a);
    checkpoint_wall = wall();
    ++checkpoints;
  };

  std::string exit_state = "completed";
  std::string message;
  int code = kOk;
  double last_progress = 0;
  try {
    while (sim.time() < c.time_end - eps) {
      if (g_stop_requested) {
        exit_state = "interrupted";
        message = "stopped by signal";
        code = kInterrupted;
        break;
      }
      if (sim.time() >= opt.stop_at - eps) {
        exit_state = "stopped";
        message = "stopped at --stop-at";
        break;
      }
      last = sim.step(std::min(snap_clock.next(), series_clock.next()));
      opt.governor->poll();
      particle_steps += static_cast<double>(sim.particles().size());
      total_iterations += last.solve.iterations;
      if (last.unknowns > 0) {
        const auto used = fluid::solver_type_from_name(last.solve.solver.empty() ? configured_solver : last.solve.solver);
        if (used && *used != fluid::SolverType::Auto) ++ppe_solves[static_cast<std::size_t>(*used)];
        ppe_probes += last.solve.probe;
      }
      ++dt_limits[fluid::to_string(sim.last_dt_limit())];
      const auto t_out = Clock::now();
      if (series_clock.due(sim.time())) write_row();
      const bool snapshot = snap_clock.due(sim.time());
      if (snapshot) write_snapshot();
      const bool checkpoint_due = c.output.checkpoint_interval > 0 ? checkpoint_clock.due(sim.time()) : snapshot;
      if (checkpoint_due && wall() - checkpoint_wall >= c.output.checkpoint_wall_interval) write_checkpoint();
      output_seconds += std::chrono::duration<double>(Clock::now() - t_out).count();
      const double w = wall();
      if (!opt.quiet && (tty ? w - last_progress > 0.2 : w - last_progress > c.output.progress_interval)) {
        last_progress = w;
        const double frac = sim.time() / c.time_end;
        const double sps = sim.steps() / std::max(w, 1e-9);
        std::fprintf(stderr, "%st = %.4f s  %5.1f%%  %6.1f steps/s  ETA %s%s", tty ? "\r" : "", sim.time(),
                     100 * frac, sps, format_duration(w * (1 - frac) / std::max(frac, 1e-12)).c_str(),
                     tty ? "   " : "\n");
      }
    }
    if (tty) std::fprintf(stderr, "\n");
  } catch (const fluid::StabilityError& e) {
    if (tty) std::fprintf(stderr, "\n");
    exit_state = "unstable";
    message = e.what();
    code = kUnstable;
    write_checkpoint();  // the last good state, before the outputs below that it does not count
    write_snapshot();  // the last good state: the simulation rolled back the failed step
    write_row();
    std::fprintf(stderr, "scour: unstable: %s; last good state (t = %.6g s) written to %s\n", e.what(),
                 sim.time(), opt.out.c_str());
  }
  // A completed run wrote its end time (the last output time); an interrupted or stopped one
  // writes the state it stopped at, unless that is a snapshot already. The checkpoint comes
  // first: a resumed run drops that extra snapshot and continues the regular ones.
  if (code != kUnstable) write_checkpoint();
  if (exit_state != "completed" && code != kUnstable && std::abs(sim.time() - last_snapshot_time) > eps)
    write_snapshot();

  const double wall_s = wall();
  const auto& tm = sim.fluid().times();
  io::JsonObject phases;
  phases.set("grid", tm.grid).set("explicit", tm.explicit_forces).set("pnd", tm.pnd).set("assembly", tm.assembly)
      .set("solve", tm.solve).set("correction", tm.correction).set("shifting", tm.shifting).set("erosion", sim.erosion_seconds())
      .set("dem", sim.dem_seconds()).set("boundaries", sim.boundary_seconds()).set("output", output_seconds);
  io::JsonObject particles;
  particles.set("start", counts_json(start_counts)).set("end", counts_json(sim.counts()));
  io::JsonObject limits;
  for (const auto& [k, v] : dt_limits) limits.set(k, v);
  io::JsonObject ppe_solves_json;
  for (std::size_t k = 0; k < fluid::kConcreteSolverTypes; ++k)
    if (ppe_solves[k] > 0)
      ppe_solves_json.set(std::string(fluid::solver_type_name(static_cast<fluid::SolverType>(k))), ppe_solves[k]);
  io::JsonObject s;
  s.set("case", c.name)
      .set("case_file", c.file.string())
      .set("dimension", c.dimension)
      .set("steps", sim.steps())
      .set("sim_time", sim.time())
      .set("wall_seconds", wall_s)
      .set("mean_step_ms", sim.steps() ? 1e3 * wall_s / sim.steps() : 0.0)
      .set("us_per_particle_step", particle_steps > 0 ? 1e6 * wall_s / particle_steps : 0.0)
      .set("threads", opt.governor->max_threads())
      .set("threads_mode", std::string(opt.governor->adaptive() ? "auto" : "fixed"))
      .set("mean_threads", opt.governor->mean_threads())
      .set("thread_changes", opt.governor->changes())
      .set("solver", std::string(fluid::solver_type_name(c.fluid.solver.type)))
      .set("mean_ppe_iterations", sim.steps() ? double(total_iterations) / sim.steps() : 0.0)
      .set("ppe_solves", ppe_solves_json)
      .set("ppe_probes", ppe_probes)
      .set("phase_seconds", phases)
      .set("dt_limits", limits)
      .set("particles", particles)
      .set("removed_particles", sim.removed())
      .set("removed_sediment", sim.removed_sediment())
      .set("outflow_particles", sim.outflow_removed())
      .set("generated_particles", sim.generated())
      .set("skipped", sim.skipped())
      .set("snapshots", snapshots.count())
      .set("checkpoints", checkpoints)
      .set("exit", exit_state);
  if (!message.empty()) s.set("message", message);
  io::write_text_atomic(opt.out / "summary.json", s.dump() + "\n");
  if (!opt.quiet && exit_state == "completed")
    std::fprintf(stderr, "scour: %s: %ld steps, %.4g s simulated in %.1f s; output in %s\n", c.name.c_str(),
                 sim.steps(), sim.time(), wall_s, opt.out.c_str());
  if (code == kInterrupted || exit_state == "stopped")
    std::fprintf(stderr, "scour: %s at t = %.6g s; checkpoint in %s (continue with scour run --resume %s)\n",
                 code == kInterrupted ? "interrupted" : "stopped", sim.time(), (opt.out / "checkpoint.h5").c_str(),
                 opt.out.c_str());
  return code;
}

}  // namespace

io::Archive load_checkpoint(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  const fs::path file = dir / "checkpoint.h5", case_file = dir / "case.toml";
  if (!fs::is_directory(dir)) throw scene::CaseError("--resume " + dir.string() + ": no such output directory");
  if (!fs::exists(file))
    throw scene::CaseError("--resume " + dir.string() + ": no checkpoint.h5 there (the run wrote none; start it again)");
  if (!fs::exists(case_file)) throw scene::CaseError("--resume " + dir.string() + ": no case.toml there");
  io::Archive a;
  try {
    a = io::read_archive(file);
    if (a.text_at("format") != "scour checkpoint") throw io::ArchiveError("not a scour checkpoint");
  } catch (const std::runtime_error& e) {
    throw scene::CaseError(file.string() + ": unreadable checkpoint (" + e.what() + ")");
  }
  const auto version = a.i64.count("version") ? a.integer("version") : -1;
  if (version != kCheckpointVersion)
    throw scene::CaseError(file.string() + ": checkpoint version " + std::to_string(version) +
                           ", this scour reads version " + std::to_string(kCheckpointVersion));
  std::ifstream in(case_file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (text.str() != a.text_at("case"))
    throw scene::CaseError(case_file.string() +
                           ": changed since the checkpoint was written (a resumed run must be the same case)");
  return a;
}

int run_case(const scene::Case& c, const RunOptions& options) {
  if (c.dry && options.resume) throw scene::CaseError("--resume: dry granular cases write no checkpoint; run them again");
  ThreadGovernor governor(options.threads > 0 ? options.threads : omp_get_num_procs(), options.threads == 0);
  RunOptions opt = options;
  opt.governor = &governor;
  if (c.dry) return run_dry(c, opt);
  return c.dimension == 3 ? run_dim<3>(c, opt) : run_dim<2>(c, opt);
}

}  // namespace scour::app
