#include "scour/coupling/planar_parts.hpp"

#include "scour/coupling/keys.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace scour::coupling {

namespace {
bool has_movable_bed(std::span<const std::uint8_t> flags) {
  return std::any_of(flags.begin(), flags.end(), [](std::uint8_t f) { return f & fluid::flag::movable_bed; });
}
}  // namespace

void RheologyParams::validate() const {
  core::require(key::sediment_hold_viscosity, hold_viscosity);
  core::require(key::sediment_hold_speed, hold_speed);
}

PlanarParts<2>::PlanarParts(const SimulationConfig& cfg, fluid::Particles<2>& p)
    : erosion_enabled_(cfg.erosion_enabled), erosion_start_(cfg.erosion_start), sand_(cfg.sand), outflows_(cfg.outflows) {
  sand_.validate();
  cfg.rheology.validate();
  const double l0 = cfg.fluid.spacing;
  l0_ = l0;
  if (cfg.sediment_mode == SedimentMode::Pickup && cfg.rheology.type == Rheology::Repose) {
    hold_on_ = true;
    release_flow_ = cfg.erosion.u_bcr;
    hold_nu_ = cfg.rheology.hold_viscosity;
    hold_speed_ = cfg.rheology.hold_speed;
    tan_repose_ = std::tan(cfg.slump.repose_deg * std::numbers::pi / 180.0);
  }
  if (has_movable_bed(p.flags)) {
    erosion_ = std::make_unique<ErosionModel>(cfg.erosion, l0, p);
    slump_ = SlopeFailure(cfg.slump, l0);
    bed_profile(erosion_->bed(), p, z_bed_);
    z_ref_ = reference_profile(erosion_->bed(), cfg.reference_bed, z_bed_);
    z_sand_ref_ = reference_profile(erosion_->bed(), cfg.reference_bed, sand_z(p));
  }
  for (const auto& spec : cfg.inflows) {
    inflow_.emplace_back(spec, l0);
    inflow_.back().adopt(p);
    if (cfg.time_end > 0) max_generated_ += inflow_.back().max_generated(0.0, cfg.time_end);
  }
  for (const auto& o : outflows_) o.validate();
  if (cfg.sediment_mode != SedimentMode::Dem) return;
  FluidConstants fc;
  fc.spacing = l0;
  fc.density = cfg.fluid.density;
  fc.viscosity = cfg.fluid.viscosity;
  fc.gravity = Vec2(cfg.fluid.gravity[0], cfg.fluid.gravity[1]);
  fc.re_pnd = cfg.fluid.re_pnd;
  grains_ = std::make_unique<GrainPhase>(cfg.grains, fc);
  // Released grains get a bed slot, so that they can join the bed when they settle.
  if (erosion_)
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.kind[i] == fluid::Kind::Sediment) erosion_->add_slot(p.id[i], p.position[i]);
  grains_->adopt(p);
}

PlanarParts<3>::PlanarParts(const SimulationConfig& cfg, const fluid::Particles<3>& p) {
  if (has_movable_bed(p.flags)) throw std::invalid_argument("movable beds are 2D only (the slope fit of eqs. 6-7 is a line)");
  if (!cfg.inflows.empty() || !cfg.outflows.empty()) throw std::invalid_argument("inflow and outflow boundaries are 2D only");
  if (cfg.sediment_mode == SedimentMode::Dem) throw std::invalid_argument("sediment.mode = dem is 2D only");
}

void PlanarParts<2>::set_sediment_hold(const fluid::Particles<2>& p, fluid::FluidSolver<2>& fluid) {
  if (!hold_on_ || !erosion_) return;
  const std::size_t n = p.size();
  const MovableBed& bed = erosion_->bed();
  // The candidates (at hold_speed) and the sand the slope check sees (at its rest_speed).
  const double speeds[] = {hold_speed_, sand_.rest_speed};
  resting_sediment(bed, p, speeds, resting_);
  const std::vector<char>& candidate = resting_[0];
  if (std::find(candidate.begin(), candidate.end(), 1) == candidate.end()) {
    if (hold_set_) fluid.set_hold_viscosity({}, 0.0);
    hold_set_ = false;
    return;
  }
  // The sand surface on the slope check's gauge, and each candidate's nearest column.
  SandSurfaceParams top = sand_;
  top.gauge_radius = kSlumpGauge;
  sand_surface(bed, p, top, resting_[1], z_hold_);
  const auto cx = bed.column_x();
  const double slack = slump_slack(l0_, tan_repose_);
  hold_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!candidate[i]) continue;
    const double x = p.position[i][0];
    const auto it = std::lower_bound(cx.begin(), cx.end(), x);
    std::size_t c = static_cast<std::size_t>(it - cx.begin());
    if (c == cx.size() || (c > 0 && x - cx[c - 1] < cx[c] - x)) --c;
    const bool top_layer = p.position[i][1] > z_hold_[c] - 1.5 * l0_;
    if (top_layer && slump_excess(cx, z_hold_, c, tan_repose_, kSlumpWindow * l0_) > slack) continue;
    hold_[i] = hold_nu_;
  }
  fluid.set_hold_viscosity(hold_, release_flow_);
  hold_set_ = true;
}

void PlanarParts<2>::erode(fluid::Particles<2>& p, fluid::FluidSolver<2>& fluid, double time, double dt) {
  last_erosion_ = {};
  sand_stale_ = true;  // the fluid step moved the sediment
  if (!erosion_) return;
  // With the pick-up rules off the bed's own rule (rewet_only) still runs.
  const bool picking = erosion_enabled_ && time >= erosion_start_;
  if (!picking && !erosion_->any_covered()) return;
  if (fluid.grid().list().offset.size() != p.size() + 1) fluid.rebuild_neighbours(p);
  if (!picking) {
    last_erosion_ = erosion_->rewet_only(p, fluid.grid().list());
    return;
  }
  last_erosion_ = erosion_->apply(p, fluid.grid().list(), time, dt);
  slump_.apply(p, *erosion_, fluid.grid().list(), sand_, time, last_erosion_);
  if (last_erosion_.picked_shear + last_erosion_.picked_impact + last_erosion_.picked_slump > 0)
    bed_profile(erosion_->bed(), p, z_bed_);
}

void PlanarParts<2>::move_grains(fluid::Particles<2>& p, const fluid::Particles<2>& before,
                                 fluid::FluidSolver<2>& fluid, double dt) {
  last_grains_ = {};
  if (!grains_) return;
  const int picked = last_erosion_.picked_shear + last_erosion_.picked_impact + last_erosion_.picked_slump;
  const int adopted = picked > 0 ? grains_->adopt(p) : 0;
  if (fluid.grid().list().offset.size() != p.size() + 1) fluid.rebuild_neighbours(p);
  last_grains_ = grains_->step(p, before, fluid.grid().list(), dt, erosion_.get());
  last_grains_.adopted = adopted;
  total_resettled_ += last_grains_.resettled;
  if (last_grains_.resettled > 0 && erosion_) bed_profile(erosion_->bed(), p, z_bed_);
}

std::size_t PlanarParts<2>::apply_inflows(fluid::Particles<2>& p, const fluid::Particles<2>& before, double time,
                                          double dt) {
  std::size_t generated = 0;
  for (auto& in : inflow_) generated += in.apply(p, before, time, dt);
  return generated;
}

std::size_t PlanarParts<2>::mark_outflows(const fluid::Particles<2>& p, double time,
                                          std::span<std::uint8_t> keep) const {
  std::size_t n = 0;
  for (const auto& o : outflows_) n += mark_outflow(o, p, time, keep);
  return n;
}

std::size_t PlanarParts<2>::mark_inflow_sediment(const fluid::Particles<2>& p, std::span<std::uint8_t> keep) const {
  std::size_t n = 0;
  for (const auto& in : inflow_) n += in.mark_sediment(p, keep);
  return n;
}

void PlanarParts<2>::forget_removed(const fluid::Particles<2>& p) {
  if (grains_) grains_->forget_missing(p);
}

double PlanarParts<2>::outflow_level(double time) const {
  return outflows_.empty() ? 0.0 : table_value(outflows_.front().level, time);
}

std::span<const double> PlanarParts<2>::sand_z(const fluid::Particles<2>& p) const {
  if (!erosion_) return {};
  if (sand_stale_) sand_surface(erosion_->bed(), p, sand_, z_sand_);
  sand_stale_ = false;
  return z_sand_;
}

double PlanarParts<2>::bed_probe(const ProbeSpec& pr, const fluid::Particles<2>& p) const {
  if (!erosion_) return 0.0;
  const auto& bed = erosion_->bed();
  switch (pr.type) {
    case ProbeType::ScourDepth: return scour_depth_max(bed.column_x(), z_sand_ref_, sand_z(p), pr.lo[0], pr.hi[0]);
    case ProbeType::BedVolume: return surface_volume(bed, sand_z(p), pr.lo[0], pr.hi[0]);
    case ProbeType::ScourDepthBed: return scour_depth_max(bed.column_x(), z_ref_, z_bed_, pr.lo[0], pr.hi[0]);
    case ProbeType::BedVolumeBed: return bed_volume(bed, p, pr.lo[0], pr.hi[0]);
    default: return 0.0;
  }
}

PlanarState PlanarParts<2>::state() const {
  PlanarState s;
  if (erosion_) {
    s.erosion = erosion_->state();
    s.slump = slump_.state();
    s.z_bed = z_bed_;
  }
  for (const auto& in : inflow_) s.inflow_last_column.push_back(in.last_column());
  if (grains_) s.grains = grains_->state();
  s.total_resettled = total_resettled_;
  return s;
}

void PlanarParts<2>::set_state(PlanarState s) {
  if (erosion_) {
    erosion_->set_state(std::move(*s.erosion));
    slump_.set_state(s.slump);
    z_bed_.assign(s.z_bed.begin(), s.z_bed.end());
    sand_stale_ = true;
  }
  for (std::size_t k = 0; k < inflow_.size(); ++k) inflow_[k].set_last_column(s.inflow_last_column[k]);
  if (grains_) grains_->set_state(std::move(*s.grains));
  total_resettled_ = s.total_resettled;
}

}  // namespace scour::coupling
