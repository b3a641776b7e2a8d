#include "scour/coupling/simulation.hpp"

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace scour::coupling {

template <int D>
Simulation<D>::Simulation(const SimulationConfig& cfg, fluid::Particles<D> initial)
    : cfg_(cfg), p_(std::move(initial)), fluid_(cfg.fluid) {
  // Initial PND so that probes and the first snapshot see meaningful values.
  fluid_.rebuild_neighbours(p_);
  const double l0 = cfg_.fluid.spacing;
  fluid::particle_number_density<D>(p_.position, fluid_.grid().list(), cfg_.fluid.re_pnd * l0, l0, p_.pnd);
  const bool has_bed = std::any_of(p_.flags.begin(), p_.flags.end(),
                                   [](std::uint8_t f) { return f & fluid::flag::movable_bed; });
  if constexpr (D == 2) {
    if (has_bed) {
      erosion_ = std::make_unique<ErosionModel>(cfg_.erosion, l0, p_);
      bed_profile(erosion_->bed(), p_, z_bed_);
      z_ref_ = reference_profile(erosion_->bed(), cfg_.reference_bed, z_bed_);
    }
    std::size_t extra = 0;
    for (const auto& spec : cfg_.inflows) {
      inflow_.emplace_back(spec, l0);
      inflow_.back().adopt(p_);
      if (cfg_.time_end > 0) extra += inflow_.back().max_generated(0.0, cfg_.time_end);
    }
    for (const auto& o : cfg_.outflows) o.validate();
    // Every particle an inflow adds fits: the step loop never reallocates the store.
    if (extra) {
      p_.reserve(p_.size() + extra);
      last_good_.reserve(p_.size() + extra);
      scratch_.reserve(p_.size() + extra);
      keep_.reserve(p_.size() + extra);
    }
  } else {
    if (has_bed) throw std::invalid_argument("movable beds are 2D only (the slope fit of eqs. 6-7 is a line)");
    if (!cfg_.inflows.empty() || !cfg_.outflows.empty())
      throw std::invalid_argument("inflow and outflow boundaries are 2D only");
  }
  if (cfg_.sediment_mode == SedimentMode::Dem) {
    if constexpr (D == 2) {
      FluidConstants fc;
      fc.spacing = l0;
      fc.density = cfg_.fluid.density;
      fc.viscosity = cfg_.fluid.viscosity;
      fc.gravity = Vec2(cfg_.fluid.gravity[0], cfg_.fluid.gravity[1]);
      fc.re_pnd = cfg_.fluid.re_pnd;
      grains_ = std::make_unique<GrainPhase>(cfg_.grains, fc);
      // Released grains get a bed slot, so that they can join the bed when they settle.
      if (erosion_)
        for (std::size_t i = 0; i < p_.size(); ++i)
          if (p_.kind[i] == fluid::Kind::Sediment) erosion_->add_slot(p_.id[i], p_.position[i]);
      grains_->adopt(p_);
    } else {
      throw std::invalid_argument("sediment.mode = dem is 2D only");
    }
  }
}

template <int D>
double Simulation<D>::outflow_level() const {
  if constexpr (D == 2) {
    if (!cfg_.outflows.empty()) return table_value(cfg_.outflows.front().level, time_);
  }
  return 0.0;
}

// Erosion after a successful fluid step, before any particle leaves the store, so that the
// fluid's neighbour list still matches the particle order. The rollback copy is taken before
// the fluid step, and a failed fluid step never reaches this, so the erosion state and the
// particles stay consistent.
template <int D>
void Simulation<D>::erode() {
  last_erosion_ = {};
  if constexpr (D == 2) {
    if (!erosion_ || !cfg_.erosion_enabled || time_ < cfg_.erosion_start) return;
    if (fluid_.grid().list().offset.size() != p_.size() + 1) fluid_.rebuild_neighbours(p_);
    last_erosion_ = erosion_->apply(p_, fluid_.grid().list());
    if (last_erosion_.picked_shear + last_erosion_.picked_impact > 0) bed_profile(erosion_->bed(), p_, z_bed_);
  }
}

// dem mode: grains picked this step enter the DEM; then the DEM sub-steps, the two-way
// exchange and resettlement (GrainPhase::step), on the fluid's neighbour list of this step.
template <int D>
void Simulation<D>::move_grains(double dt) {
  last_grains_ = {};
  if constexpr (D == 2) {
    if (!grains_) return;
    const int adopted = last_erosion_.picked_shear + last_erosion_.picked_impact > 0 ? grains_->adopt(p_) : 0;
    if (fluid_.grid().list().offset.size() != p_.size() + 1) fluid_.rebuild_neighbours(p_);
    last_grains_ = grains_->step(p_, last_good_, fluid_.grid().list(), dt, erosion_.get());
    last_grains_.adopted = adopted;
    total_resettled_ += last_grains_.resettled;
    if (last_grains_.resettled > 0 && erosion_) bed_profile(erosion_->bed(), p_, z_bed_);
  }
}

template <int D>
fluid::StepReport Simulation<D>::step(double t_stop) {
  if (cfg_.reorder_interval > 0 && steps_ % cfg_.reorder_interval == 0 && steps_ > 0) {
    // FluidSolver::store_order of the current positions. After a restart, the order saved with
    // the checkpoint (the cells and slices of an unbounded domain follow the particles'
    // bounding box at the last build, which the restart does not repeat).
    if (!restored_order_) fluid_.store_order(p_, order_);
    if (order_.size() == p_.size()) p_.permute(order_, scratch_);
  }
  restored_order_ = false;
  auto [dt, limit] = fluid_.stable_dt(p_);
  // Reach t_stop in equal steps no larger than the stable one: a sliver step (or any jump
  // in Δt) kicks the PND source, whose pressure scales as 1/Δt².
  const double left = t_stop - time_;
  const double n = std::max(1.0, std::ceil(left / dt * (1.0 - 1e-9)));
  dt = left / n;
  last_good_ = p_;
  try {
    fluid::StepReport rep = fluid_.step(p_, dt, time_);
    time_ += dt;
    ++steps_;
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    erode();
    const auto t1 = Clock::now();
    move_grains(dt);
    const auto t2 = Clock::now();
    if constexpr (D == 2)
      for (auto& in : inflow_) generated_ += in.apply(p_, last_good_, time_, dt);
    const std::size_t removed_before = removed_;
    remove_outside();
    if constexpr (D == 2) {
      if (grains_ && removed_ != removed_before) grains_->forget_missing(p_);
    }
    erosion_seconds_ += std::chrono::duration<double>(t1 - t0).count();
    if (grains_) dem_seconds_ += std::chrono::duration<double>(t2 - t1).count();  // pickup mode has no grain phase
    boundary_seconds_ += std::chrono::duration<double>(Clock::now() - t2).count();
    last_limit_ = limit;
    return rep;
  } catch (const fluid::StabilityError&) {
    std::swap(p_, last_good_);
    throw;
  }
}

// Particles that leave the domain (a splash over an open tank top) or are taken by an
// outflow are removed and counted, never silently lost.
template <int D>
void Simulation<D>::remove_outside() {
  const auto& lo = cfg_.fluid.domain_lo;
  const auto& hi = cfg_.fluid.domain_hi;
  keep_.assign(p_.size(), 1);
  std::size_t out = 0;
  if constexpr (D == 2)
    for (const auto& o : cfg_.outflows) {
      const std::size_t n = mark_outflow(o, p_, time_, keep_);
      outflow_removed_ += n;
      out += n;
    }
#pragma omp parallel for schedule(static, fluid::kParticleChunk) reduction(+ : out)
  for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(p_.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (!keep_[i]) continue;
    if (!fluid::moves(p_.kind[i])) continue;
    for (int k = 0; k < D; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (p_.position[i][k] < lo[kk] || p_.position[i][k] > hi[kk]) {
        keep_[i] = 0;
        ++out;
        break;
      }
    }
  }
  if (!out) return;
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (!keep_[i] && p_.kind[i] == fluid::Kind::Sediment) ++removed_sediment_;
  removed_ += p_.compact(keep_);
}

template <int D>
Counts Simulation<D>::counts() const {
  Counts c;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const bool bed = p_.flags[i] & fluid::flag::movable_bed;
    switch (p_.kind[i]) {
      case fluid::Kind::Water: ++c.water; break;
      case fluid::Kind::Sediment: ++c.sediment; break;
      case fluid::Kind::WallSurface: bed ? ++c.bed : ++c.wall; break;
      case fluid::Kind::Dummy: bed ? ++c.bed : ++c.dummy; break;
    }
  }
  return c;
}

template <int D>
void Simulation<D>::probe_values(std::vector<double>& out) const {
  out.clear();
  for (const auto& pr : cfg_.probes) {
    if (pr.type == ProbeType::Discharge) {
      out.push_back(discharge<D>(pr, p_, cfg_.fluid.spacing));
      continue;
    }
    if (!is_bed_probe(pr.type)) {
      out.push_back(evaluate<D>(pr, p_, fluid_.ref_pnd().n0));
      continue;
    }
    double v = 0;
    if constexpr (D == 2) {
      if (erosion_) {
        const auto& bed = erosion_->bed();
        v = pr.type == ProbeType::ScourDepth ? scour_depth_max(bed.column_x(), z_ref_, z_bed_, pr.lo[0], pr.hi[0])
                                             : bed_volume(bed, p_, pr.lo[0], pr.hi[0]);
      }
    }
    out.push_back(v);
  }
}

template <int D>
void Simulation<D>::add_inactive(std::vector<std::string>& s) const {
  if (!cfg_.fluid.skip_inactive) return;
  char line[160];
  std::snprintf(line, sizeof line, "%.0f fixed particles a step on average (of %zu), far from any water or grain: left out of the grid and operators",
                fluid_.mean_inactive(), p_.size());
  s.push_back(line);
}

template <int D>
std::vector<std::string> Simulation<D>::skipped() const {
  std::vector<std::string> s;
  if (!erosion_) {
    s.push_back("erosion (no movable bed)");
    if (!grains_) s.push_back("dem (no sediment module in this scene)");
    add_inactive(s);
    return s;
  }
  if (!cfg_.erosion_enabled) s.push_back("erosion (erosion.enabled = false)");
  if (!grains_) s.push_back("dem (sediment.mode = pickup)");
  add_inactive(s);
  return s;
}

namespace {

template <int D>
void put_vectors(io::Archive& a, const std::string& name, const std::vector<fluid::Vec<D>>& v) {
  auto& o = a.f64[name];
  o.resize(D * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < D; ++k) o[D * i + static_cast<std::size_t>(k)] = v[i][k];
}

// A checkpoint value that is NaN or Inf would be run on (or crash the neighbour grid): refused.
const std::vector<double>& finite_at(const io::Archive& a, const std::string& name, std::size_t n) {
  const auto& v = a.f64_at(name, n);
  for (double x : v)
    if (!std::isfinite(x)) throw io::ArchiveError("entry " + name + " holds a non-finite value");
  return v;
}

template <int D>
void get_vectors(const io::Archive& a, const std::string& name, std::size_t n, std::vector<fluid::Vec<D>>& v) {
  const auto& src = finite_at(a, name, D * n);
  v.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k) v[i][k] = src[D * i + static_cast<std::size_t>(k)];
}

template <class T>
void get_values(const std::vector<T>& src, std::vector<T>& dst) {
  dst.assign(src.begin(), src.end());  // keeps the reserved capacity (inflows)
}

}  // namespace

template <int D>
void Simulation<D>::save(io::Archive& a) const {
  a.put_int("sim.dimension", D);
  a.put("sim.time", time_);
  a.put_int("sim.steps", steps_);
  a.put_int("sim.last_limit", static_cast<std::int64_t>(last_limit_));
  a.put_int("sim.removed", static_cast<std::int64_t>(removed_));
  a.put_int("sim.removed_sediment", static_cast<std::int64_t>(removed_sediment_));
  a.put_int("sim.outflow_removed", static_cast<std::int64_t>(outflow_removed_));
  a.put_int("sim.generated", static_cast<std::int64_t>(generated_));
  a.put_int("sim.total_resettled", total_resettled_);
  a.put("sim.erosion_seconds", erosion_seconds_);
  a.put("sim.boundary_seconds", boundary_seconds_);
  a.put("sim.dem_seconds", dem_seconds_);
  a.put_int("fluid.failed_solves", fluid_.failed_solves());
  const fluid::SolverMemory mem = fluid_.solver_memory();
  a.put_int("fluid.solver_choice", mem.choice);
  a.put_int("fluid.solver_since_probe", mem.since_probe);
  // The order the next sort of the store would use (FluidSolver::store_order; the dataset is
  // named for the cell order, the only one when it was added).
  std::vector<int> order;
  fluid_.store_order(p_, order);
  a.put_int<int>("sim.cell_order", order);

  put_vectors<D>(a, "particles.position", p_.position);
  put_vectors<D>(a, "particles.velocity", p_.velocity);
  a.put("particles.pressure", p_.pressure);
  a.put("particles.pnd", p_.pnd);
  std::vector<std::int64_t> kind(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) kind[i] = static_cast<std::int64_t>(p_.kind[i]);
  a.i64["particles.kind"] = kind;
  a.put_int<std::uint8_t>("particles.flags", p_.flags);
  a.i64["particles.id"] = p_.id;
  a.put_int("particles.next_id", p_.next_id);

  if (erosion_) {
    erosion_->save(a, "erosion.");
    a.put("erosion.z_bed", z_bed_);
  }
  std::vector<double> inflow;
  if constexpr (D == 2)
    for (const auto& in : inflow_) inflow.push_back(in.last_column());
  a.put("inflow.last_column", inflow);
  a.put_int("sim.dem", grains_ ? 1 : 0);
  if constexpr (D == 2)
    if (grains_) grains_->save(a, "dem.");
}

template <int D>
void Simulation<D>::restore(const io::Archive& a) {
  if (a.integer("sim.dimension") != D) throw io::ArchiveError("checkpoint is of a different dimension");
  if ((grains_ != nullptr) != (a.integer("sim.dem") != 0))
    throw io::ArchiveError("checkpoint and case differ in sediment.mode");
  if ((erosion_ != nullptr) != (a.f64.count("erosion.z_bed") > 0))
    throw io::ArchiveError("checkpoint and case differ in having a movable bed");

  const std::size_t n = a.i64_at("particles.id").size();
  get_vectors<D>(a, "particles.position", n, p_.position);
  get_vectors<D>(a, "particles.velocity", n, p_.velocity);
  get_values(finite_at(a, "particles.pressure", n), p_.pressure);
  get_values(finite_at(a, "particles.pnd", n), p_.pnd);
  const auto& kind = a.i64_at("particles.kind", n);
  p_.kind.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (kind[i] < 0 || kind[i] > 3) throw io::ArchiveError("checkpoint has a particle of unknown kind");
    p_.kind[i] = static_cast<fluid::Kind>(kind[i]);
  }
  a.get_int("particles.flags", p_.flags, static_cast<long>(n));
  get_values(a.i64_at("particles.id", n), p_.id);
  p_.next_id = a.integer("particles.next_id");

  time_ = finite_at(a, "sim.time", 1)[0];
  steps_ = a.integer("sim.steps");
  last_limit_ = static_cast<fluid::DtLimit>(a.integer("sim.last_limit"));
  removed_ = static_cast<std::size_t>(a.integer("sim.removed"));
  removed_sediment_ = static_cast<std::size_t>(a.integer("sim.removed_sediment"));
  outflow_removed_ = static_cast<std::size_t>(a.integer("sim.outflow_removed"));
  generated_ = static_cast<std::size_t>(a.integer("sim.generated"));
  total_resettled_ = a.integer("sim.total_resettled");
  erosion_seconds_ = a.scalar("sim.erosion_seconds");
  boundary_seconds_ = a.scalar("sim.boundary_seconds");
  // Checkpoints written before the DEM had its own timer counted it in the boundaries'.
  dem_seconds_ = a.f64.count("sim.dem_seconds") ? a.scalar("sim.dem_seconds") : 0.0;
  fluid_.set_failed_solves(static_cast<int>(a.integer("fluid.failed_solves")));
  // Checkpoints written before auto probed have no solver memory: auto probes on the next
  // large system (which the run that wrote them never did).
  if (a.i64.count("fluid.solver_choice")) {
    try {
      fluid_.set_solver_memory({static_cast<int>(a.integer("fluid.solver_choice")),
                                static_cast<int>(a.integer("fluid.solver_since_probe"))});
    } catch (const std::invalid_argument& e) {
      throw io::ArchiveError(std::string("checkpoint: ") + e.what());
    }
  }
  a.get_int("sim.cell_order", order_);
  restored_order_ = true;

  if (erosion_) {
    erosion_->restore(a, "erosion.");
    get_values(a.f64_at("erosion.z_bed", z_bed_.size()), z_bed_);
  }
  const auto& inflow = a.f64_at("inflow.last_column", inflow_.size());
  if constexpr (D == 2)
    for (std::size_t k = 0; k < inflow_.size(); ++k) inflow_[k].set_last_column(inflow[k]);
  if constexpr (D == 2)
    if (grains_) grains_->restore(a, "dem.");
  // Probes and the first output see the restored state.
  fluid_.rebuild_neighbours(p_);
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace scour::coupling
