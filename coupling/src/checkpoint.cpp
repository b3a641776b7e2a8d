#include "scour/coupling/checkpoint.hpp"

#include <Eigen/Core>

#include <cmath>
#include <stdexcept>
#include <string>

namespace scour::coupling {

namespace {

using V2 = Eigen::Vector2d;

// ---- writing ------------------------------------------------------------------------------

// Rows of N values (vectors, spins) as one flat array, row after row.
template <int N>
void put_rows(io::Archive& a, const std::string& name, const std::vector<Eigen::Matrix<double, N, 1>>& v) {
  auto& o = a.f64[name];
  o.resize(N * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < N; ++k) o[N * i + static_cast<std::size_t>(k)] = v[i][k];
}

// ---- reading: every value checked (a NaN or Inf would be run on, or crash the grid) ---------

[[noreturn]] void non_finite(const std::string& name) {
  throw io::ArchiveError("entry " + name + " holds a non-finite value");
}

const std::vector<double>& finite_at(const io::Archive& a, const std::string& name, std::size_t n) {
  const auto& v = a.f64_at(name, n);
  for (double x : v)
    if (!std::isfinite(x)) non_finite(name);
  return v;
}

template <int N>
void get_rows(const io::Archive& a, const std::string& name, std::size_t n, std::vector<Eigen::Matrix<double, N, 1>>& v) {
  const auto& src = finite_at(a, name, N * n);
  v.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < N; ++k) v[i][k] = src[N * i + static_cast<std::size_t>(k)];
}

void get_doubles(const io::Archive& a, const std::string& name, std::size_t n, std::vector<double>& v) {
  const auto& src = finite_at(a, name, n);
  v.assign(src.begin(), src.end());
}

// ---- the movable bed and its erosion model ("erosion.") ------------------------------------

void save_bed(io::Archive& a, const std::string& prefix, const MovableBed::State& s) {
  put_rows(a, prefix + "position", s.position);
  a.put_int<int>(prefix + "column", s.column);
  std::vector<std::int64_t> start{0}, list;
  for (const auto& v : s.neighbours) {
    list.insert(list.end(), v.begin(), v.end());
    start.push_back(static_cast<std::int64_t>(list.size()));
  }
  a.i64[prefix + "nbr_start"] = start;
  a.i64[prefix + "nbr"] = list;
}

// `s` comes in with the shape of the case's bed and leaves with the checkpoint's values.
void restore_bed(const io::Archive& a, const std::string& prefix, std::size_t columns, MovableBed::State& s) {
  const std::size_t n = s.position.size();
  const auto& x = a.f64_at(prefix + "position", 2 * n);
  const auto& col = a.i64_at(prefix + "column", n);
  const auto& start = a.i64_at(prefix + "nbr_start", n + 1);
  const auto& list = a.i64_at(prefix + "nbr");
  const auto ncol = static_cast<std::int64_t>(columns);
  if (start[0] != 0 || start[n] != static_cast<std::int64_t>(list.size()))
    throw io::ArchiveError("checkpoint entry " + prefix + "nbr_start does not fit " + prefix + "nbr");
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(x[2 * k]) || !std::isfinite(x[2 * k + 1])) non_finite(prefix + "position");
    if (col[k] < 0 || col[k] >= std::max<std::int64_t>(ncol, 1) || start[k + 1] < start[k])
      throw io::ArchiveError("checkpoint entry " + prefix + " out of range");
  }
  for (std::int64_t t : list)
    if (t < 0 || t >= static_cast<std::int64_t>(n)) throw io::ArchiveError("checkpoint entry " + prefix + "nbr out of range");
  for (std::size_t k = 0; k < n; ++k) {
    s.position[k] = Vec2(x[2 * k], x[2 * k + 1]);
    s.column[k] = static_cast<int>(col[k]);
    s.neighbours[k].assign(list.begin() + start[k], list.begin() + start[k + 1]);
  }
}

void save_erosion(io::Archive& a, const std::string& prefix, const ErosionModel::State& s) {
  a.put_int(prefix + "slots", static_cast<std::int64_t>(s.bed.position.size()));
  a.put(prefix + "ring_u", s.ring_u);
  a.put(prefix + "ring_v", s.ring_v);
  a.put_int<long>(prefix + "samples", s.samples);
  // Time mode's sample clock and the values it interpolates from (written in steps mode too).
  a.put_int(prefix + "next_sample", s.next_sample);
  a.put(prefix + "last_time", s.last_time);
  a.put(prefix + "last_u", s.last_u);
  a.put(prefix + "last_v", s.last_v);
  a.put_int<std::uint8_t>(prefix + "has_last", s.has_last);
  a.put(prefix + "theta", s.theta);
  put_rows(a, prefix + "flow", s.flow);
  a.put_int(prefix + "slopes_dirty", s.slopes_dirty ? 1 : 0);
  a.put_int(prefix + "total_shear", s.total_shear);
  a.put_int(prefix + "total_impact", s.total_impact);
  a.put_int<std::uint8_t>(prefix + "covered", s.covered);
  a.put_int(prefix + "total_rewetted", s.total_rewetted);
  save_bed(a, prefix + "bed.", s.bed);
}

void restore_erosion(const io::Archive& a, const std::string& prefix, std::size_t columns, ErosionModel::State& s) {
  const std::size_t n = s.bed.position.size();
  if (a.integer(prefix + "slots") != static_cast<std::int64_t>(n))
    throw io::ArchiveError("checkpoint bed has " + std::to_string(a.integer(prefix + "slots")) +
                           " slots, the case's bed " + std::to_string(n));
  const auto& ru = a.f64_at(prefix + "ring_u", s.ring_u.size());
  const auto& rv = a.f64_at(prefix + "ring_v", s.ring_v.size());
  s.ring_u.assign(ru.begin(), ru.end());
  s.ring_v.assign(rv.begin(), rv.end());
  a.get_int(prefix + "samples", s.samples, static_cast<long>(n));
  // Checkpoints written before the windows had a clock were of steps mode, which needs none.
  if (a.i64.count(prefix + "next_sample")) {
    s.next_sample = a.integer(prefix + "next_sample");
    s.last_time = finite_at(a, prefix + "last_time", 1)[0];
    get_doubles(a, prefix + "last_u", n, s.last_u);
    get_doubles(a, prefix + "last_v", n, s.last_v);
    a.get_int(prefix + "has_last", s.has_last, static_cast<long>(n));
  }
  const auto& th = a.f64_at(prefix + "theta", n);
  s.theta.assign(th.begin(), th.end());
  const auto& fl = a.f64_at(prefix + "flow", 2 * n);
  for (std::size_t k = 0; k < n; ++k) s.flow[k] = Vec2(fl[2 * k], fl[2 * k + 1]);
  s.slopes_dirty = a.integer(prefix + "slopes_dirty") != 0;
  s.total_shear = a.integer(prefix + "total_shear");
  s.total_impact = a.integer(prefix + "total_impact");
  // Checkpoints written before the rewetting rule hold no covered slots: none is followed.
  if (a.i64.count(prefix + "covered")) a.get_int(prefix + "covered", s.covered, static_cast<long>(n));
  else s.covered.assign(n, 0);
  s.total_rewetted = a.i64.count(prefix + "total_rewetted") ? a.integer(prefix + "total_rewetted") : 0;
  restore_bed(a, prefix + "bed.", columns, s.bed);
}

// ---- the grain phase ("dem."): the DEM with its contact histories, and its own clocks ------

void save_grains(io::Archive& a, const std::string& prefix, const GrainPhase::State& s) {
  const sediment::DemCheckpoint<2>& c = s.dem;
  const auto& g = c.grains;
  put_rows(a, prefix + "position", g.position);
  put_rows(a, prefix + "velocity", g.velocity);
  put_rows(a, prefix + "omega", g.omega);
  a.put(prefix + "diameter", g.diameter);
  a.put(prefix + "mass", g.mass);
  a.put(prefix + "inertia", g.inertia);
  a.i64[prefix + "id"] = g.id;
  a.put_int<std::uint8_t>(prefix + "fixed", g.fixed);
  a.put_int<std::uint8_t>(prefix + "sleeping", g.sleeping);
  a.put_int(prefix + "next_id", g.next_id);
  put_rows(a, prefix + "force", c.force);
  put_rows(a, prefix + "torque", c.torque);
  put_rows(a, prefix + "vp", c.vp);
  put_rows(a, prefix + "wp", c.wp);
  put_rows(a, prefix + "ext_force", c.ext_force);
  put_rows(a, prefix + "ext_torque", c.ext_torque);
  put_rows(a, prefix + "ext_at_sleep", c.ext_at_sleep);
  a.put(prefix + "slow_time", c.slow_time);
  std::vector<std::int64_t> ids;
  std::vector<V2> slip;
  std::vector<Eigen::Matrix<double, 1, 1>> roll;
  for (const auto& x : c.contacts) {
    ids.push_back(x.a);
    ids.push_back(x.b);
    slip.push_back(x.slip);
    roll.push_back(x.roll);
  }
  a.i64[prefix + "contact_ids"] = ids;
  put_rows(a, prefix + "contact_slip", slip);
  put_rows(a, prefix + "contact_roll", roll);
  a.put_int<std::uint8_t>(prefix + "wall_active", c.wall_active);
  a.put(prefix + "time", c.time);
  a.put(prefix + "dt_override", c.dt_override);
  a.i64[prefix + "counters"] = {static_cast<std::int64_t>(c.steps), static_cast<std::int64_t>(c.rebuilds),
                                static_cast<std::int64_t>(c.pair_evals)};
  a.i64[prefix + "flags"] = {c.forces_valid, c.have_gravity, c.had_load};
  a.put(prefix + "last_gravity", std::vector<double>{c.last_gravity[0], c.last_gravity[1]});
  a.put(prefix + "rest_time", s.rest_time);
  put_rows(a, prefix + "rest_anchor", s.rest_anchor);
  put_rows(a, prefix + "u_prev", s.u_prev);
  a.put_int<std::uint8_t>(prefix + "u_prev_set", s.u_prev_set);
  a.put(prefix + "dt_prev", s.dt_prev);
  put_rows(a, prefix + "pick", s.pick);
  a.put(prefix + "pick_far", s.pick_far);
  a.put(prefix + "pick_time", s.pick_time);
  std::vector<std::int64_t> rid;
  std::vector<V2> rfrom, rto;
  std::vector<double> rtime;
  for (const Rejoin& r : s.rejoined) rid.push_back(r.id), rfrom.push_back(r.from), rto.push_back(r.to), rtime.push_back(r.moving_time);
  a.i64[prefix + "rejoined_id"] = rid;
  put_rows(a, prefix + "rejoined_from", rfrom);
  put_rows(a, prefix + "rejoined_to", rto);
  a.put(prefix + "rejoined_time", rtime);
}

GrainPhase::State restore_grains(const io::Archive& a, const std::string& prefix) {
  GrainPhase::State s;
  sediment::DemCheckpoint<2>& c = s.dem;
  auto& g = c.grains;
  const std::size_t n = a.i64_at(prefix + "id").size();
  get_rows(a, prefix + "position", n, g.position);
  get_rows(a, prefix + "velocity", n, g.velocity);
  get_rows(a, prefix + "omega", n, g.omega);
  get_doubles(a, prefix + "diameter", n, g.diameter);
  get_doubles(a, prefix + "mass", n, g.mass);
  get_doubles(a, prefix + "inertia", n, g.inertia);
  g.id = a.i64_at(prefix + "id", n);
  a.get_int(prefix + "fixed", g.fixed, static_cast<long>(n));
  a.get_int(prefix + "sleeping", g.sleeping, static_cast<long>(n));
  g.next_id = a.integer(prefix + "next_id");
  get_rows(a, prefix + "force", n, c.force);
  get_rows(a, prefix + "torque", n, c.torque);
  get_rows(a, prefix + "vp", n, c.vp);
  get_rows(a, prefix + "wp", n, c.wp);
  get_rows(a, prefix + "ext_force", n, c.ext_force);
  get_rows(a, prefix + "ext_torque", n, c.ext_torque);
  get_rows(a, prefix + "ext_at_sleep", n, c.ext_at_sleep);
  get_doubles(a, prefix + "slow_time", n, c.slow_time);
  const auto& ids = a.i64_at(prefix + "contact_ids");
  if (ids.size() % 2) throw io::ArchiveError("entry " + prefix + "contact_ids has an odd length");
  const std::size_t nc = ids.size() / 2;
  std::vector<V2> slip;
  std::vector<Eigen::Matrix<double, 1, 1>> roll;
  get_rows(a, prefix + "contact_slip", nc, slip);
  get_rows(a, prefix + "contact_roll", nc, roll);
  for (std::size_t k = 0; k < nc; ++k) c.contacts.push_back({ids[2 * k], ids[2 * k + 1], slip[k], roll[k]});
  a.get_int(prefix + "wall_active", c.wall_active);
  c.time = a.scalar(prefix + "time");
  c.dt_override = a.scalar(prefix + "dt_override");
  const auto& counters = a.i64_at(prefix + "counters", 3);
  c.steps = static_cast<std::uint64_t>(counters[0]);
  c.rebuilds = static_cast<std::uint64_t>(counters[1]);
  c.pair_evals = static_cast<std::uint64_t>(counters[2]);
  const auto& flags = a.i64_at(prefix + "flags", 3);
  c.forces_valid = flags[0] != 0;
  c.have_gravity = flags[1] != 0;
  c.had_load = flags[2] != 0;
  const auto& lg = a.f64_at(prefix + "last_gravity", 2);
  c.last_gravity = V2(lg[0], lg[1]);
  get_doubles(a, prefix + "rest_time", n, s.rest_time);
  get_rows(a, prefix + "rest_anchor", n, s.rest_anchor);
  const std::size_t nid = a.i64_at(prefix + "u_prev_set").size();
  get_rows(a, prefix + "u_prev", nid, s.u_prev);
  a.get_int(prefix + "u_prev_set", s.u_prev_set);
  s.dt_prev = a.scalar(prefix + "dt_prev");
  get_rows(a, prefix + "pick", n, s.pick);
  get_doubles(a, prefix + "pick_far", n, s.pick_far);
  get_doubles(a, prefix + "pick_time", n, s.pick_time);
  const auto& rid = a.i64_at(prefix + "rejoined_id");
  const std::size_t nr = rid.size();
  std::vector<V2> rfrom, rto;
  std::vector<double> rtime;
  get_rows(a, prefix + "rejoined_from", nr, rfrom);
  get_rows(a, prefix + "rejoined_to", nr, rto);
  get_doubles(a, prefix + "rejoined_time", nr, rtime);
  for (std::size_t k = 0; k < nr; ++k) s.rejoined.push_back({rid[k], rfrom[k], rto[k], rtime[k]});
  return s;
}

}  // namespace

template <int D>
void save_checkpoint(const Simulation<D>& sim, io::Archive& a) {
  const SimulationState<D> s = sim.state();
  a.put_int("sim.dimension", D);
  a.put("sim.time", s.time);
  a.put_int("sim.steps", s.steps);
  a.put_int("sim.last_limit", static_cast<std::int64_t>(s.last_limit));
  a.put_int("sim.removed", static_cast<std::int64_t>(s.removed));
  a.put_int("sim.removed_sediment", static_cast<std::int64_t>(s.removed_sediment));
  a.put_int("sim.outflow_removed", static_cast<std::int64_t>(s.outflow_removed));
  a.put_int("sim.generated", static_cast<std::int64_t>(s.generated));
  a.put_int("sim.total_resettled", s.planar.total_resettled);
  a.put("sim.erosion_seconds", s.erosion_seconds);
  a.put("sim.boundary_seconds", s.boundary_seconds);
  a.put("sim.dem_seconds", s.dem_seconds);
  a.put_int("fluid.failed_solves", s.failed_solves);
  const fluid::SolverMemory mem = s.solver.value_or(fluid::SolverMemory{});
  a.put_int("fluid.solver_choice", mem.choice);
  a.put_int("fluid.solver_since_probe", mem.since_probe);
  // cg-amg's reused multigrid hierarchy (solver.amg_reuse > 1), when there is one
  if (!mem.amg_ints.empty()) {
    a.i64["fluid.amg_ints"] = mem.amg_ints;
    a.put("fluid.amg_reals", mem.amg_reals);
  }
  // The order the next sort of the store would use (the dataset is named for the cell order,
  // the only one when it was added).
  a.put_int<int>("sim.cell_order", s.order);

  const auto& p = s.particles;
  put_rows(a, "particles.position", p.position);
  put_rows(a, "particles.velocity", p.velocity);
  a.put("particles.pressure", p.pressure);
  a.put("particles.pnd", p.pnd);
  std::vector<std::int64_t> kind(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) kind[i] = static_cast<std::int64_t>(p.kind[i]);
  a.i64["particles.kind"] = kind;
  a.put_int<std::uint8_t>("particles.flags", p.flags);
  a.i64["particles.id"] = p.id;
  a.put_int("particles.next_id", p.next_id);

  if (s.planar.erosion) {
    save_erosion(a, "erosion.", *s.planar.erosion);
    a.put("slump.next", s.planar.slump.next);
    a.put_int("slump.total", s.planar.slump.total);
    a.put("erosion.z_bed", s.planar.z_bed);
  }
  a.put("inflow.last_column", s.planar.inflow_last_column);
  a.put_int("sim.dem", s.planar.grains ? 1 : 0);
  if (s.planar.grains) save_grains(a, "dem.", *s.planar.grains);
}

template <int D>
void restore_checkpoint(Simulation<D>& sim, const io::Archive& a) {
  SimulationState<D> s = sim.state();  // the case's shapes, filled from the checkpoint below
  PlanarState& planar = s.planar;
  if (a.integer("sim.dimension") != D) throw io::ArchiveError("checkpoint is of a different dimension");
  if (planar.grains.has_value() != (a.integer("sim.dem") != 0))
    throw io::ArchiveError("checkpoint and case differ in sediment.mode");
  if (planar.erosion.has_value() != (a.f64.count("erosion.z_bed") > 0))
    throw io::ArchiveError("checkpoint and case differ in having a movable bed");

  auto& p = s.particles;
  const std::size_t n = a.i64_at("particles.id").size();
  get_rows(a, "particles.position", n, p.position);
  get_rows(a, "particles.velocity", n, p.velocity);
  get_doubles(a, "particles.pressure", n, p.pressure);
  get_doubles(a, "particles.pnd", n, p.pnd);
  const auto& kind = a.i64_at("particles.kind", n);
  p.kind.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (kind[i] < 0 || kind[i] > 3) throw io::ArchiveError("checkpoint has a particle of unknown kind");
    p.kind[i] = static_cast<fluid::Kind>(kind[i]);
  }
  a.get_int("particles.flags", p.flags, static_cast<long>(n));
  p.id = a.i64_at("particles.id", n);
  p.next_id = a.integer("particles.next_id");

  s.time = finite_at(a, "sim.time", 1)[0];
  s.steps = a.integer("sim.steps");
  s.last_limit = static_cast<fluid::DtLimit>(a.integer("sim.last_limit"));
  s.removed = static_cast<std::size_t>(a.integer("sim.removed"));
  s.removed_sediment = static_cast<std::size_t>(a.integer("sim.removed_sediment"));
  s.outflow_removed = static_cast<std::size_t>(a.integer("sim.outflow_removed"));
  s.generated = static_cast<std::size_t>(a.integer("sim.generated"));
  planar.total_resettled = a.integer("sim.total_resettled");
  s.erosion_seconds = a.scalar("sim.erosion_seconds");
  s.boundary_seconds = a.scalar("sim.boundary_seconds");
  // Checkpoints written before the DEM had its own timer counted it in the boundaries'.
  s.dem_seconds = a.f64.count("sim.dem_seconds") ? a.scalar("sim.dem_seconds") : 0.0;
  s.failed_solves = static_cast<int>(a.integer("fluid.failed_solves"));
  // Checkpoints written before auto probed have no solver memory: auto probes on the next
  // large system (which the run that wrote them never did).
  s.solver.reset();
  if (a.i64.count("fluid.solver_choice"))
    s.solver = fluid::SolverMemory{static_cast<int>(a.integer("fluid.solver_choice")),
                                   static_cast<int>(a.integer("fluid.solver_since_probe"))};
  if (s.solver && a.i64.count("fluid.amg_ints")) {
    s.solver->amg_ints = a.i64_at("fluid.amg_ints");
    const auto& r = a.f64_at("fluid.amg_reals");
    s.solver->amg_reals.assign(r.begin(), r.end());
  }
  a.get_int("sim.cell_order", s.order);

  if (planar.erosion) {
    const std::size_t columns = sim.erosion() ? sim.erosion()->bed().column_x().size() : 0;
    restore_erosion(a, "erosion.", columns, *planar.erosion);
    // A checkpoint written before the slope check existed has none: its clock starts now.
    if (a.f64.count("slump.next")) {
      planar.slump.next = finite_at(a, "slump.next", 1)[0];
      planar.slump.total = a.integer("slump.total");
    }
    const auto& z = a.f64_at("erosion.z_bed", planar.z_bed.size());
    planar.z_bed.assign(z.begin(), z.end());
  }
  const auto& inflow = a.f64_at("inflow.last_column", planar.inflow_last_column.size());
  planar.inflow_last_column.assign(inflow.begin(), inflow.end());
  if (planar.grains) planar.grains = restore_grains(a, "dem.");
  try {
    sim.set_state(std::move(s));
  } catch (const std::invalid_argument& e) {
    throw io::ArchiveError(std::string("checkpoint: ") + e.what());
  }
}

template void save_checkpoint<2>(const Simulation<2>&, io::Archive&);
template void save_checkpoint<3>(const Simulation<3>&, io::Archive&);
template void restore_checkpoint<2>(Simulation<2>&, const io::Archive&);
template void restore_checkpoint<3>(Simulation<3>&, const io::Archive&);

}  // namespace scour::coupling
