#include "run.hpp"

#include "dry_run.hpp"
#include "run_parts.hpp"
#include "thread_governor.hpp"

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

// 42s, 3m05s, 2h10m; "--" for an unknown duration (progress lines).
std::string format_duration(double s) {
  char b[32];
  if (!std::isfinite(s) || s < 0) return "--";
  if (s < 60) std::snprintf(b, sizeof b, "%.0fs", s);
  else if (s < 3600) std::snprintf(b, sizeof b, "%dm%02ds", int(s) / 60, int(s) % 60);
  else std::snprintf(b, sizeof b, "%dh%02dm", int(s) / 3600, (int(s) % 3600) / 60);
  return b;
}

namespace {

using Clock = std::chrono::steady_clock;

// The one piece of global state: a signal handler can only set a flag of this type
// (set by SIGINT/SIGTERM, read by the step loop, which then checkpoints and exits 130).
volatile std::sig_atomic_t g_stop_requested = 0;
extern "C" void on_signal(int) { g_stop_requested = 1; }


io::JsonObject counts_json(const coupling::Counts& c) {
  io::JsonObject o;
  o.set("water", c.water).set("sediment", c.sediment).set("bed", c.bed).set("wall", c.wall).set("dummy", c.dummy);
  return o;
}


coupling::SimulationConfig simulation_config(const scene::Case& c) {
  coupling::SimulationConfig cfg;
  cfg.fluid = c.fluid;
  cfg.probes = c.probes;
  cfg.erosion_enabled = c.erosion_enabled;
  cfg.erosion_start = c.erosion_start;
  cfg.erosion = c.erosion;
  cfg.sediment_mode = c.sediment_mode;
  cfg.grains = c.grains;
  for (const auto& q : c.reference_bed) cfg.reference_bed.emplace_back(q[0], q[1]);
  cfg.sand = c.sand;
  cfg.slump = c.slump;
  cfg.rheology = c.rheology;
  cfg.inflows = c.inflows;
  cfg.outflows = c.outflows;
  cfg.time_end = c.time_end;
  return cfg;
}

// The progress line: in place on a terminal (five times a second), else one line every
// output.progress_interval wall seconds.
class Progress {
 public:
  Progress(bool quiet, double interval) : quiet_(quiet), tty_(!quiet && isatty(STDERR_FILENO)), interval_(interval) {}
  bool tty() const { return tty_; }
  void update(double t, double end, long steps, double wall) {
    if (quiet_ || (tty_ ? wall - last_ <= 0.2 : wall - last_ <= interval_)) return;
    last_ = wall;
    const double frac = t / end;
    const double sps = steps / std::max(wall, 1e-9);
    std::fprintf(stderr, "%st = %.4f s  %5.1f%%  %6.1f steps/s  ETA %s%s", tty_ ? "\r" : "", t, 100 * frac, sps,
                 format_duration(wall * (1 - frac) / std::max(frac, 1e-12)).c_str(), tty_ ? "   " : "\n");
  }
  void end_line() const {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool quiet_, tty_;
  double interval_, last_ = 0;
};

// The process's resident memory now (bytes; Linux /proc/self/statm, 0 where it cannot be read).
double resident_bytes() {
  std::ifstream f("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  if (!(f >> pages_total >> pages_resident)) return 0.0;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// summary.json "memory": what the run held, so that a user can size a larger run, and whether
// it grew while the run went on (it should not: every buffer is sized by the particle count).
struct MemoryTrace {
  double before = 0;  // before the particles were built: the program and its libraries
  double early = 0;   // after the 100th step, every buffer allocated
  double half = 0;    // at the first step past the middle of this part's simulated span
  double end = 0;
  long early_step = -1;
  double half_time = -1;
  io::JsonObject json(std::size_t particles) const {
    io::JsonObject m;
    const double mib = 1.0 / (1024.0 * 1024.0);
    m.set("rss_before_mib", before * mib).set("rss_end_mib", end * mib);
    if (particles > 0 && end > before) m.set("bytes_per_particle", (end - before) / static_cast<double>(particles));
    if (early_step >= 0) m.set("rss_early_mib", early * mib).set("early_step", early_step).set("growth_mib", (end - early) * mib);
    // Growth over the second half: a run that holds its buffers at their high-water mark
    // after its first seconds reads 0 here, whatever it grew while it warmed up.
    if (half_time >= 0)
      m.set("rss_half_mib", half * mib).set("half_time", half_time).set("growth_second_half_mib", (end - half) * mib);
    return m;
  }
};

// summary.json "steady": the cost per particle-step from the first step past a fifth of this
// part's simulated span to its end, without the start-up (first allocations and their page
// faults, a first pressure from rest), which in short runs of many particles is most of the
// wall time.
struct SteadyCost {
  double from_time = -1, wall = 0, particle_steps = 0;
  long step = 0, iterations = 0;
  void mark(double t, double wall_now, const RunStats& st, long steps) {
    from_time = t, wall = wall_now, particle_steps = st.particle_steps, step = steps, iterations = st.total_iterations;
  }
  void add_to(io::JsonObject& s, double wall_end, const RunStats& st, long steps) const {
    const double ps = st.particle_steps - particle_steps;
    if (from_time < 0 || steps <= step || ps <= 0) return;
    io::JsonObject o;
    o.set("from_time", from_time)
        .set("from_step", step)
        .set("steps", steps - step)
        .set("us_per_particle_step", 1e6 * (wall_end - wall) / ps)
        .set("mean_ppe_iterations", double(st.total_iterations - iterations) / double(steps - step));
    s.set("steady", o);
  }
};

// How the run ended (summary.json "exit", the process's exit code).
struct RunEnd {
  std::string state = "completed";  // completed | interrupted | stopped | unstable
  std::string message;
  int code = kOk;
};

template <int D>
void write_summary(const scene::Case& c, const RunOptions& opt, const coupling::Simulation<D>& sim,
                   const coupling::Counts& start_counts, const RunStats& stats, std::size_t snapshots,
                   std::size_t checkpoints, const RunEnd& end, double wall_s, const MemoryTrace& memory,
                   const SteadyCost& steady) {
  const auto& tm = sim.fluid().times();
  io::JsonObject phases;
  phases.set("grid", tm.grid).set("explicit", tm.explicit_forces).set("pnd", tm.pnd).set("assembly", tm.assembly)
      .set("solve", tm.solve).set("correction", tm.correction).set("shifting", tm.shifting).set("erosion", sim.erosion_seconds())
      .set("dem", sim.dem_seconds()).set("boundaries", sim.boundary_seconds()).set("output", stats.output_seconds);
  io::JsonObject particles;
  particles.set("start", counts_json(start_counts)).set("end", counts_json(sim.counts()));
  io::JsonObject limits;
  for (const auto& [k, v] : stats.dt_limits) limits.set(k, v);
  io::JsonObject ppe_solves_json;
  for (std::size_t k = 0; k < fluid::kConcreteSolverTypes; ++k)
    if (stats.ppe_solves[k] > 0)
      ppe_solves_json.set(std::string(fluid::solver_type_name(static_cast<fluid::SolverType>(k))), stats.ppe_solves[k]);
  io::JsonObject s;
  s.set("case", c.name)
      .set("case_file", c.file.string())
      .set("dimension", c.dimension)
      .set("steps", sim.steps())
      .set("sim_time", sim.time())
      .set("wall_seconds", wall_s)
      .set("mean_step_ms", sim.steps() ? 1e3 * wall_s / sim.steps() : 0.0)
      .set("us_per_particle_step", stats.particle_steps > 0 ? 1e6 * wall_s / stats.particle_steps : 0.0)
      .set("threads", opt.governor->max_threads())
      .set("threads_mode", std::string(opt.governor->adaptive() ? "auto" : "fixed"))
      .set("mean_threads", opt.governor->mean_threads())
      .set("thread_changes", opt.governor->changes())
      .set("solver", std::string(fluid::solver_type_name(c.fluid.solver.type)))
      .set("mean_ppe_iterations", sim.steps() ? double(stats.total_iterations) / sim.steps() : 0.0)
      .set("ppe_solves", ppe_solves_json)
      .set("ppe_probes", stats.ppe_probes)
      .set("phase_seconds", phases)
      .set("dt_limits", limits)
      .set("particles", particles)
      .set("removed_particles", sim.removed())
      .set("removed_sediment", sim.removed_sediment())
      .set("outflow_particles", sim.outflow_removed())
      .set("generated_particles", sim.generated())
      .set("rewetted_particles", sim.erosion() ? sim.erosion()->total_rewetted() : 0L)
      .set("skipped", sim.skipped())
      .set("snapshots", snapshots)
      .set("checkpoints", checkpoints)
      .set("memory", memory.json(sim.particles().size()))
      .set("exit", end.state);
  steady.add_to(s, wall_s, stats, sim.steps());
  if (c.fluid.scheme.turbulence == fluid::Turbulence::Sps) s.set("eddy_viscosity_max", sim.fluid().peak_eddy_viscosity());
  if (!end.message.empty()) s.set("message", end.message);
  io::write_text_atomic(opt.out / "summary.json", s.dump() + "\n");
}

// dem mode: every grain that rejoined the bed, where it left the bed (or was released) and
// where it rejoined (rejoined.csv; docs/coupling.md section 5).
template <int D>
void write_rejoined(const RunOptions& opt, const coupling::Simulation<D>& sim) {
  if (!sim.grains()) return;
  std::ostringstream o;
  o.precision(9);
  o << "id,x_from,z_from,x_to,z_to,distance,moving_time\n";
  for (const auto& r : sim.grains()->rejoined())
    o << r.id << ',' << r.from.x() << ',' << r.from.y() << ',' << r.to.x() << ',' << r.to.y() << ','
      << (r.to - r.from).norm() << ',' << r.moving_time << '\n';
  io::write_text_atomic(opt.out / "rejoined.csv", o.str());
}

template <int D>
int run_dim(const scene::Case& c, const RunOptions& opt) {
  MemoryTrace memory;
  memory.before = resident_bytes();
  coupling::Simulation<D> sim(simulation_config(c), scene::build_particles<D>(c));
  const coupling::Counts start_counts = sim.counts();
  const io::Archive* resume = opt.resume;
  if (resume) {
    try {
      coupling::restore_checkpoint(sim, *resume);
    } catch (const io::ArchiveError& e) {
      throw scene::CaseError((opt.out / "checkpoint.h5").string() + ": " + e.what());
    }
    if (c.resolved_toml != resume->text_at("case")) {
      // The case changed on resume (time.end, output keys), or this build resolves it with
      // keys the build that wrote it did not have (at their defaults). The checkpoint first,
      // then case.toml: both always name the case the run continues, so it resumes again.
      io::Archive updated = *resume;
      updated.text["case"] = c.resolved_toml;
      io::write_archive(opt.out / "checkpoint.h5", updated);
      io::write_text_atomic(opt.out / "case.toml", c.resolved_toml);
    }
  } else {
    prepare_output(opt.out);
    io::write_text_atomic(opt.out / "case.toml", c.resolved_toml);
    for (const std::string& w : coupling::idle_probes(c.probes, sim.particles())) std::fprintf(stderr, "scour: warning: %s\n", w.c_str());
  }
  RunOutput<D> output(sim, opt.out, resume);
  OutputSchedule schedule(c.output, c.time_end);
  RunStats stats;
  const auto t_wall0 = Clock::now();
  const double wall_before = resume ? resume->scalar("out.wall_seconds") : 0.0;  // of the run's earlier parts
  auto wall = [&] { return wall_before + std::chrono::duration<double>(Clock::now() - t_wall0).count(); };
  fluid::StepReport last{};
  if (resume) {
    schedule.restore(*resume, sim.time(), opt.changed_on_resume);
    stats.restore(*resume, sim.steps(), sim.particles().size());
  } else {
    output.write_snapshot();
    output.write_row(last, wall());
  }
  // The full state between two steps, and how much of the output it accounts for.
  Checkpointer<D> checkpointer(opt.out / "checkpoint.h5", c.resolved_toml, resume ? sim.steps() : -1, wall());
  auto write_checkpoint = [&] { checkpointer.write(sim, output, schedule, stats, wall()); };

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  Progress progress(opt.quiet, c.output.progress_interval);
  const double eps = schedule.eps();
  const std::string_view configured_solver = fluid::solver_type_name(c.fluid.solver.type);
  RunEnd end;
  constexpr long kEarlyStep = 100;  // steps of this part of the run before memory is first read
  long steps_here = 0;
  const double part_end = std::min(c.time_end, opt.stop_at);  // where this part of the run stops
  const double half_way = 0.5 * (sim.time() + part_end);
  const double steady_from = sim.time() + 0.2 * (part_end - sim.time());
  SteadyCost steady;
  try {
    while (sim.time() < c.time_end - eps) {
      if (g_stop_requested) {
        end = {"interrupted", "stopped by signal", kInterrupted};
        break;
      }
      if (sim.time() >= opt.stop_at - eps) {
        end = {"stopped", "stopped at --stop-at", kOk};
        break;
      }
      last = sim.step(schedule.next_stop());
      opt.governor->poll();
      stats.count_step(last, configured_solver, sim.particles().size(), sim.last_dt_limit());
      if (memory.early_step < 0 && ++steps_here == kEarlyStep) memory.early = resident_bytes(), memory.early_step = sim.steps();
      if (steady.from_time < 0 && sim.time() >= steady_from) steady.mark(sim.time(), wall(), stats, sim.steps());
      if (memory.half_time < 0 && memory.early_step >= 0 && sim.time() >= half_way)
        memory.half = resident_bytes(), memory.half_time = sim.time();
      const auto t_out = Clock::now();
      const OutputSchedule::Due due = schedule.due(sim.time());
      if (due.row) output.write_row(last, wall());
      if (due.snapshot) output.write_snapshot();
      if (due.checkpoint && checkpointer.wall_due(wall(), c.output.checkpoint_wall_interval)) write_checkpoint();
      stats.output_seconds += std::chrono::duration<double>(Clock::now() - t_out).count();
      progress.update(sim.time(), c.time_end, sim.steps(), wall());
    }
    progress.end_line();
  } catch (const fluid::StabilityError& e) {
    progress.end_line();
    end = {"unstable", e.what(), kUnstable};
    write_checkpoint();  // the last good state, before the outputs below that it does not count
    output.write_snapshot();  // the last good state: the simulation rolled back the failed step
    output.write_row(last, wall());
    std::fprintf(stderr, "scour: unstable: %s; last good state (t = %.6g s) written to %s\n", e.what(),
                 sim.time(), opt.out.c_str());
  }
  // A completed run wrote its end time (the last output time); an interrupted or stopped one
  // writes the state it stopped at, unless that is a snapshot already. The checkpoint comes
  // first: a resumed run drops that extra snapshot and continues the regular ones.
  if (end.code != kUnstable) write_checkpoint();
  if (end.state != "completed" && end.code != kUnstable && std::abs(sim.time() - output.last_snapshot_time()) > eps)
    output.write_snapshot();

  const double wall_s = wall();
  memory.end = resident_bytes();
  write_summary(c, opt, sim, start_counts, stats, output.snapshots(), checkpointer.written(), end, wall_s, memory, steady);
  write_rejoined(opt, sim);
  if (!opt.quiet && end.state == "completed")
    std::fprintf(stderr, "scour: %s: %ld steps, %.4g s simulated in %.1f s; output in %s\n", c.name.c_str(),
                 sim.steps(), sim.time(), wall_s, opt.out.c_str());
  if (end.code == kInterrupted || end.state == "stopped")
    std::fprintf(stderr, "scour: %s at t = %.6g s; checkpoint in %s (continue with scour run --resume %s)\n",
                 end.code == kInterrupted ? "interrupted" : "stopped", sim.time(), (opt.out / "checkpoint.h5").c_str(),
                 opt.out.c_str());
  return end.code;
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
