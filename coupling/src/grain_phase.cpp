#include "scour/coupling/grain_phase.hpp"

#include "scour/coupling/grain_forces.hpp"
#include "scour/coupling/keys.hpp"
#include "scour/fluid/fluid_solver.hpp"
#include "scour/fluid/kernel.hpp"
#include "scour/fluid/keys.hpp"
#include "scour/sediment/grains.hpp"
#include "scour/sediment/keys.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace scour::coupling {

namespace {
using V2 = Eigen::Vector2d;

sediment::ContactParams with_stiffness(const GrainParams& g, double l0, double grain_mass) {
  sediment::ContactParams c = g.contact;
  // Softened stiffness (docs/dem.md §4): an undamped head-on impact of a grain on a wall at
  // contact.impact_velocity overlaps by max_overlap d.
  c.stiffness = sediment::stiffness_for_overlap(grain_mass, c.impact_velocity, g.max_overlap * l0);
  return c;
}

sediment::SleepParams no_sleep() {
  sediment::SleepParams s;
  s.enabled = false;  // fluid forces change every step: resettlement replaces sleeping
  return s;
}

constexpr double kProxyReach = 2.0;  // × l0: fixed particles this close to a grain enter the DEM
constexpr double kInnerRing = 1.5;   // × l0: inner radius of the ring that samples the undisturbed flow

}  // namespace

void GrainParams::validate() const {
  using core::require;
  require(fluid::key::sediment_density, density);
  require(key::sediment_added_mass, added_mass);
  require(key::sediment_fluid_radius, fluid_radius);
  require(key::sediment_resettle_speed, resettle_speed);
  require(key::sediment_resettle_time, resettle_time);
  require(key::sediment_cover_ratio, cover_ratio);
  require(sediment::key::contact_max_overlap, max_overlap);
  contact.validate();
}

GrainPhase::GrainPhase(const GrainParams& g, const FluidConstants& f)
    : gp_(g),
      fc_(f),
      l0_(f.spacing),
      m_s_(sediment::sphere_mass(f.spacing, g.density)),
      m_a_(g.added_mass * f.density * sediment::sphere_mass(f.spacing, 1.0)),
      vol_(sediment::sphere_mass(f.spacing, 1.0)),
      m_w_(f.density * f.spacing * f.spacing * f.spacing),
      n0_pnd_(fluid::lattice_reference<2>(f.re_pnd * f.spacing, f.spacing).n0),
      re_f_(g.fluid_radius * f.spacing),
      dem_(sediment::Grains<2>{}, (g.validate(), with_stiffness(g, f.spacing, sediment::sphere_mass(f.spacing, g.density) +
                                                                                 g.added_mass * f.density *
                                                                                     sediment::sphere_mass(f.spacing, 1.0))),
           no_sleep()) {}

std::size_t GrainPhase::moving() const { return dem_.grains().count_mobile(); }

void GrainPhase::index_particles(const fluid::Particles<2>& p) {
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(p.next_id, 0));
  index_of_id_.assign(n, -1);
  for (std::size_t i = 0; i < p.size(); ++i) index_of_id_[static_cast<std::size_t>(p.id[i])] = static_cast<int>(i);
  const auto& g = dem_.grains();
  dem_of_id_.assign(n, -1);
  for (std::size_t k = 0; k < g.size(); ++k) dem_of_id_[static_cast<std::size_t>(g.id[k])] = static_cast<int>(k);
}

int GrainPhase::adopt(fluid::Particles<2>& p) {
  index_particles(p);
  auto& g = dem_.grains();
  int added = 0;
  bool changed = false;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] != fluid::Kind::Sediment || (p.flags[i] & fluid::flag::driven)) continue;
    p.flags[i] = static_cast<std::uint8_t>(p.flags[i] | fluid::flag::driven);
    const int k = dem_of_id_[static_cast<std::size_t>(p.id[i])];
    if (k >= 0) {  // it was a fixed (bed) grain of the DEM: now it moves
      dem_.set_fixed(static_cast<std::size_t>(k), false);
      g.velocity[static_cast<std::size_t>(k)] = p.velocity[i];
    } else {
      const std::size_t q = g.add(p.position[i], l0_, gp_.density, false, p.id[i]);
      g.mass[q] = m_s_ + m_a_;  // the DEM moves the grain with its added mass (docs/coupling.md §3)
      g.velocity[q] = p.velocity[i];
      changed = true;
    }
    ++added;
  }
  if (changed) dem_.grains_changed();
  if (added) index_particles(p);
  slow_.resize(g.size(), -1.0);
  anchor_.resize(g.size(), V2::Zero());
  return added;
}

void GrainPhase::forget_missing(const fluid::Particles<2>& p) {
  index_particles(p);
  const auto& g = dem_.grains();
  keep_.assign(g.size(), 1);
  bool any = false;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (index_of_id_[static_cast<std::size_t>(g.id[k])] < 0) keep_[k] = 0, any = true;
  if (any) remove_unkept(p);
}

// Removes the DEM grains with keep_[k] == 0, with their per-grain state.
void GrainPhase::remove_unkept(const fluid::Particles<2>& p) {
  std::size_t w = 0;
  for (std::size_t k = 0; k < keep_.size(); ++k)
    if (keep_[k]) slow_[w] = slow_[k], anchor_[w++] = anchor_[k];
  slow_.resize(w);
  anchor_.resize(w);
  dem_.remove_grains(keep_);
  index_particles(p);
}

GrainReport GrainPhase::step(fluid::Particles<2>& p, const fluid::Particles<2>& before,
                             const fluid::NeighbourList& list, double dt, ErosionModel* erosion) {
  GrainReport rep;
  index_particles(p);
  auto& g = dem_.grains();

  // 1. fixed partners: the DEM holds the mobile grains and, as fixed grains, the non-moving
  //    particles (walls, bed, resettled grains) within kProxyReach of a mobile grain
  want_.clear();
  const double rp2 = kProxyReach * kProxyReach * l0_ * l0_;
  for (std::size_t k = 0; k < g.size(); ++k) {
    if (g.fixed[k]) continue;
    const int i = index_of_id_[static_cast<std::size_t>(g.id[k])];
    for (int j : list.of(static_cast<std::size_t>(i))) {
      const auto jj = static_cast<std::size_t>(j);
      if (fluid::moves(p.kind[jj])) continue;
      if ((p.position[jj] - p.position[static_cast<std::size_t>(i)]).squaredNorm() < rp2) want_.push_back(p.id[jj]);
    }
  }
  std::sort(want_.begin(), want_.end());
  want_.erase(std::unique(want_.begin(), want_.end()), want_.end());
  keep_.assign(g.size(), 1);
  bool drop = false;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.fixed[k] && !std::binary_search(want_.begin(), want_.end(), g.id[k])) keep_[k] = 0, drop = true;
  if (drop) remove_unkept(p);
  bool added = false;
  for (std::int64_t id : want_) {
    if (dem_of_id_[static_cast<std::size_t>(id)] >= 0) continue;
    const auto i = static_cast<std::size_t>(index_of_id_[static_cast<std::size_t>(id)]);
    const std::size_t q = g.add(p.position[i], l0_, gp_.density, true, id);
    g.mass[q] = m_s_ + m_a_;
    added = true;
  }
  if (added) {
    dem_.grains_changed();
    index_particles(p);
  }
  const std::size_t ng = g.size();
  slow_.resize(ng, -1.0);
  anchor_.resize(ng, V2::Zero());
  uf_.resize(ng);
  af_.resize(ng);
  fp_.resize(ng);
  v0_.resize(ng);
  impulse_.resize(ng);
  load_.resize(ng);
  eps_.resize(ng);
  wet_.resize(ng);

  // 2. fluid quantities at the grains, held over the sub-steps
  fluid_at_grains(p, before, list);

  // 3. DEM sub-steps at the contact time step; drag from the current slip each sub-step
  const int n = std::max(1, static_cast<int>(std::ceil(dt / dem_.stable_dt() - 1e-9)));
  const double h = dt / n;
  dem_.set_dt(h);
  for (std::size_t k = 0; k < ng; ++k) {
    v0_[k] = g.velocity[k];
    impulse_[k].setZero();
  }
  // Water particles a grain may squeeze against a solid (within reach of a contact during this
  // step, with a wall, bed or grain particle closer than l0 behind them): the grain-water
  // contact keeps a grain from ploughing into water it would trap against the bed. In open
  // water the grain moves through the water by drag and pressure alone.
  close_.clear();
  for (const auto& w : contact_water_) water_slot_[static_cast<std::size_t>(w.water)] = -1;
  contact_water_.clear();
  water_walls_.clear();
  water_slot_.resize(p.size(), -1);
  const double dc = kWaterContact * l0_;
  const double reach2 = (dc + 0.5 * l0_) * (dc + 0.5 * l0_);
  for (std::size_t k = 0; k < ng; ++k) {
    if (g.fixed[k]) continue;
    const auto i = static_cast<std::size_t>(index_of_id_[static_cast<std::size_t>(g.id[k])]);
    for (int j : list.of(i)) {
      const auto jj = static_cast<std::size_t>(j);
      if (p.kind[jj] != fluid::Kind::Water || (p.position[jj] - p.position[i]).squaredNorm() >= reach2) continue;
      // only water that has a solid (wall, bed or another grain) right behind it can be trapped
      bool backed = false;
      for (int q : list.of(jj)) {
        const auto qq = static_cast<std::size_t>(q);
        if (qq == i || p.kind[qq] == fluid::Kind::Water) continue;
        if ((p.position[qq] - p.position[jj]).squaredNorm() < l0_ * l0_) backed = true;
      }
      if (!backed) continue;

      if (water_slot_[jj] < 0) {
        water_slot_[jj] = static_cast<int>(contact_water_.size());
        contact_water_.push_back({j, p.velocity[jj], V2::Zero(), V2::Zero(), V2::Zero()});
        // the water's own contacts with the non-moving solids (wall, bed, resettled grains):
        // squeezed by a grain, it must not be pushed into them within the step
        for (int q : list.of(jj)) {
          const auto qq = static_cast<std::size_t>(q);
          if (fluid::moves(p.kind[qq])) continue;
          if ((p.position[qq] - p.position[jj]).squaredNorm() < reach2)
            water_walls_.push_back({water_slot_[jj], q});
        }
      }
      // The spring stores no more than the design overlap beyond the present distance: an
      // overlap it did not build up itself (the fluid step or an earlier step without contact
      // brought the water in) is resolved by at most contact.max_overlap per step, not
      // released at once as elastic energy nobody put in.
      const double d0 = (p.position[jj] - p.position[i]).norm();
      close_.push_back({static_cast<int>(k), water_slot_[jj], std::min(dc, d0 + gp_.max_overlap * l0_)});
    }
  }
  const double kw = dem_.contact().stiffness;
  const double cw = 2.0 * 0.3 * std::sqrt(kw * m_w_);
  for (int s = 0; s < n; ++s) {
    for (std::size_t k = 0; k < ng; ++k) load_[k].setZero();
    // Two bodies: the water particle moves with the contact impulses it received so far in
    // this step (its own fluid motion is already done), so that the contact exchanges
    // momentum like a collision and dissipates energy through its dashpot. Holding the water
    // still over the sub-steps and handing it the whole impulse afterwards made the grain
    // bounce off an immovable particle that then flew off with several times the grain's
    // kinetic energy.
    for (auto& w : contact_water_) w.force.setZero();
    for (const auto& c : close_) {
      const auto k = static_cast<std::size_t>(c.grain);
      auto& w = contact_water_[static_cast<std::size_t>(c.slot)];
      const V2 r = g.position[k] - (p.position[static_cast<std::size_t>(w.water)] + w.shift);
      const double dist = r.norm();
      if (dist >= c.rest || dist == 0.0) continue;
      const V2 nrm = r / dist;
      const double vn = (g.velocity[k] - w.velocity).dot(nrm);
      const V2 f = std::max(0.0, kw * (c.rest - dist) - cw * vn) * nrm;
      load_[k] += f;
      w.force -= f;  // on the water particle
      w.from_grains -= h * f;
    }
    for (const auto& c : water_walls_) {
      auto& w = contact_water_[static_cast<std::size_t>(c.slot)];
      const V2 r = p.position[static_cast<std::size_t>(w.water)] + w.shift - p.position[static_cast<std::size_t>(c.solid)];
      const double dist = r.norm();
      if (dist >= dc || dist == 0.0) continue;
      const V2 nrm = r / dist;
      w.force += std::max(0.0, kw * (dc - dist) - cw * w.velocity.dot(nrm)) * nrm;  // a wall reaction
    }
    for (auto& w : contact_water_) {
      w.velocity += (h / m_w_) * w.force;
      w.shift += h * (w.velocity - p.velocity[static_cast<std::size_t>(w.water)]);
    }
    for (std::size_t k = 0; k < ng; ++k) {
      if (g.fixed[k]) {
        load_[k].setZero();
        continue;
      }
      if (wet_[k] != 1) {  // no water around: no added mass, so m_s dv/dt = m_s g + F_p
        load_[k] += (m_s_ + m_a_) * (fc_.gravity + fp_[k] / m_s_);
        if (wet_[k] == 2) impulse_[k] += h * fp_[k];
        continue;
      }
      const V2 slip = uf_[k] - g.velocity[k];
      const V2 f = fp_[k] + di_felice_drag<2>(slip, l0_, fc_.density, fc_.viscosity, eps_[k]) + m_a_ * af_[k];
      load_[k] += m_s_ * fc_.gravity + f;
      impulse_[k] += h * f;
    }
    dem_.step(V2::Zero(), sediment::ExternalLoad<2>{load_, {}});
  }
  dem_.set_dt(0.0);
  rep.substeps = n;

  // 4. the fluid impulse on each wet grain, exactly opposite to its water neighbours; the
  //    grain-water contact impulses to the water particles they acted on
  for (const auto& w : contact_water_) {
    const auto j = static_cast<std::size_t>(w.water);
    rep.wall_on_water += m_w_ * (w.velocity - p.velocity[j]) - w.from_grains;
    p.velocity[j] = w.velocity;
    p.position[j] += w.shift;
    rep.impulse_on_water += w.from_grains;
    rep.impulse_on_grains -= w.from_grains;
  }
  const double re2 = re_f_ * re_f_;
  for (std::size_t k = 0; k < ng; ++k) {
    if (g.fixed[k] || !wet_[k]) continue;
    if (wet_[k] == 2) {  // buoyancy in a pack without water in reach: nobody to give it back to
      rep.unmatched += impulse_[k];
      continue;
    }
    impulse_[k] -= m_a_ * (g.velocity[k] - v0_[k]);  // the added mass the DEM moved with the grain
    rep.impulse_on_grains += impulse_[k];
    const auto i = static_cast<std::size_t>(index_of_id_[static_cast<std::size_t>(g.id[k])]);
    double sw = 0;
    for (int j : list.of(i)) {
      const auto jj = static_cast<std::size_t>(j);
      if (p.kind[jj] != fluid::Kind::Water) continue;
      const double r2 = (p.position[jj] - p.position[i]).squaredNorm();
      if (r2 < re2) sw += fluid::weight(std::max(std::sqrt(r2), fluid::kMinDistanceRatio * l0_), re_f_);
    }
    if (sw <= 0) {
      rep.unmatched += impulse_[k];
      continue;
    }
    const V2 per_weight = -impulse_[k] / (sw * m_w_);
    for (int j : list.of(i)) {
      const auto jj = static_cast<std::size_t>(j);
      if (p.kind[jj] != fluid::Kind::Water) continue;
      const double r2 = (p.position[jj] - p.position[i]).squaredNorm();
      if (r2 >= re2) continue;
      const V2 du = fluid::weight(std::max(std::sqrt(r2), fluid::kMinDistanceRatio * l0_), re_f_) * per_weight;
      p.velocity[jj] += du;
      rep.impulse_on_water += m_w_ * du;
    }
  }

  // 5. the grains' new state into the fluid store
  for (std::size_t k = 0; k < ng; ++k) {
    if (g.fixed[k]) continue;
    const auto i = static_cast<std::size_t>(index_of_id_[static_cast<std::size_t>(g.id[k])]);
    p.position[i] = g.position[k];
    p.velocity[i] = g.velocity[k];
  }

  // 6. pore water drains by exchange with the grains settling onto it
  drain(p, list, rep);

  // 7. resettlement
  resettle(p, list, dt, erosion, rep);

  // 8. this step's starting water velocities, by id, for the next step's fluid acceleration
  const auto nid = static_cast<std::size_t>(std::max<std::int64_t>(before.next_id, 0));
  u_prev_.resize(nid);
  u_prev_t_.assign(nid, 0);
  for (std::size_t i = 0; i < before.size(); ++i) {
    if (before.kind[i] != fluid::Kind::Water) continue;
    const auto id = static_cast<std::size_t>(before.id[i]);
    u_prev_[id] = before.velocity[i];
    u_prev_t_[id] = 1;
  }
  dt_prev_ = dt;
  return rep;
}

void GrainPhase::fluid_at_grains(const fluid::Particles<2>& p, const fluid::Particles<2>& before,
                                 const fluid::NeighbourList& list) {
  const auto& g = dem_.grains();
  const double re_p = fc_.re_pnd * l0_;
  const double rp2 = re_p * re_p, rf2 = re_f_ * re_f_;
  const double ri2 = kInnerRing * kInnerRing * l0_ * l0_;
  const double floor = fluid::kMinDistanceRatio * l0_;
  for (std::size_t k = 0; k < g.size(); ++k) {
    uf_[k].setZero();
    af_[k].setZero();
    fp_[k].setZero();
    eps_[k] = 1.0;
    wet_[k] = 0;
    if (g.fixed[k]) continue;
    const auto i = static_cast<std::size_t>(index_of_id_[static_cast<std::size_t>(g.id[k])]);
    const V2 xi = p.position[i];
    double sw = 0, grain_pnd = 0;
    V2 u = V2::Zero(), a = V2::Zero(), grad = V2::Zero();
    Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
    const double pi = p.pressure[i];
    for (int j : list.of(i)) {
      const auto jj = static_cast<std::size_t>(j);
      const V2 r = p.position[jj] - xi;
      const double r2 = r.squaredNorm();
      const double d = std::max(std::sqrt(r2), floor);
      if (p.kind[jj] == fluid::Kind::Water && r2 < rf2) {
        // The undisturbed flow: a uniform mean over the ring r_in <= r < r_f, where the grain's
        // own displacement flow (a dipole) averages out; the nearest ring moves with the grain.
        // Water only inside r_in (a grain in a thin film): kernel weights there.
        const bool ring = r2 >= ri2;
        const double w = ring ? 1.0 : 1e-6 * fluid::weight(d, re_f_);
        sw += w;
        u += w * p.velocity[jj];
        // total acceleration over the previous coupled step (fluid step and grain reactions)
        const auto id = static_cast<std::size_t>(p.id[jj]);
        if (id < u_prev_t_.size() && u_prev_t_[id] && dt_prev_ > 0) a += w * (before.velocity[jj] - u_prev_[id]) / dt_prev_;
      }
      if (r2 >= rp2) continue;
      const double w = fluid::weight(d, re_p);
      if (p.kind[jj] == fluid::Kind::Sediment && (p.flags[jj] & fluid::flag::driven)) grain_pnd += w;
      if (!fluid::has_pressure(p.kind[jj])) continue;
      // Corrected gradient (first-order consistent for any neighbour set): M⁻¹ Σ w (p_j − p_i) r/|r|²,
      // M = Σ w r rᵀ/|r|², so a hydrostatic field gives exactly ρ g even at a wall or the bed.
      grad += w * (p.pressure[jj] - pi) * r / (d * d);
      m += w * r * r.transpose() / (d * d);
    }
    eps_[k] = voidage_from_grain_pnd(grain_pnd, n0_pnd_);
    if (sw <= 0) {
      // No water in reach: in air (p = 0) no fluid force; inside a submerged pack of grains
      // (p > 0, the pressure carried through the pack) the buoyancy of the solved field.
      if (pi > 0 && std::abs(m.determinant()) > 1e-6 * m.squaredNorm()) {
        fp_[k] = -vol_ * (m.inverse() * grad);
        wet_[k] = 2;
      }
      continue;
    }
    wet_[k] = 1;
    uf_[k] = u / sw;
    af_[k] = a / sw;
    if (gp_.pressure_gradient == PressureGradient::Flow) {
      // ∇p of the undisturbed flow from its momentum balance, −∇p = ρ (Du/Dt − g) (viscous
      // stress neglected): still water gives exactly the buoyancy −ρ V g.
      fp_[k] = fc_.density * vol_ * (af_[k] - fc_.gravity);
    } else {
      V2 gp = V2::Zero();
      if (std::abs(m.determinant()) > 1e-6 * m.squaredNorm()) gp = m.inverse() * grad;
      else gp = (2.0 / n0_pnd_) * grad;  // degenerate neighbour set: the plain eq. (2)
      fp_[k] = -vol_ * gp;  // −V ∇p of the solved pressure field at the grain
    }
  }
}

namespace {

template <int N>
void put_rows(io::Archive& a, const std::string& name, const std::vector<Eigen::Matrix<double, N, 1>>& v) {
  auto& o = a.f64[name];
  o.resize(N * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < N; ++k) o[N * i + static_cast<std::size_t>(k)] = v[i][k];
}

template <int N>
void get_rows(const io::Archive& a, const std::string& name, std::size_t n, std::vector<Eigen::Matrix<double, N, 1>>& v) {
  const auto& src = a.f64_at(name, N * n);
  v.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < N; ++k) {
      const double x = src[N * i + static_cast<std::size_t>(k)];
      if (!std::isfinite(x)) throw io::ArchiveError("entry " + name + " holds a non-finite value");
      v[i][k] = x;
    }
}

void get_doubles(const io::Archive& a, const std::string& name, std::size_t n, std::vector<double>& v) {
  const auto& src = a.f64_at(name, n);
  for (double x : src)
    if (!std::isfinite(x)) throw io::ArchiveError("entry " + name + " holds a non-finite value");
  v.assign(src.begin(), src.end());
}

}  // namespace

void GrainPhase::save(io::Archive& a, const std::string& prefix) const {
  const sediment::DemCheckpoint<2> c = dem_.checkpoint();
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
  std::vector<Eigen::Vector2d> slip;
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
  // the grain phase's own state
  a.put(prefix + "rest_time", slow_);
  put_rows(a, prefix + "rest_anchor", anchor_);
  std::vector<Eigen::Vector2d> u_prev(u_prev_t_.size(), Eigen::Vector2d::Zero());  // unset ones: 0
  for (std::size_t k = 0; k < u_prev.size(); ++k)
    if (u_prev_t_[k]) u_prev[k] = u_prev_[k];
  put_rows(a, prefix + "u_prev", u_prev);
  a.put_int<std::uint8_t>(prefix + "u_prev_set", u_prev_t_);
  a.put(prefix + "dt_prev", dt_prev_);
}

void GrainPhase::restore(const io::Archive& a, const std::string& prefix) {
  sediment::DemCheckpoint<2> c;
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
  std::vector<Eigen::Vector2d> slip;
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
  c.last_gravity = Eigen::Vector2d(lg[0], lg[1]);
  try {
    dem_.restore(c);
  } catch (const std::invalid_argument& e) {
    throw io::ArchiveError(e.what());
  }
  get_doubles(a, prefix + "rest_time", n, slow_);
  get_rows(a, prefix + "rest_anchor", n, anchor_);
  const std::size_t nid = a.i64_at(prefix + "u_prev_set").size();
  get_rows(a, prefix + "u_prev", nid, u_prev_);
  a.get_int(prefix + "u_prev_set", u_prev_t_);
  dt_prev_ = a.scalar(prefix + "dt_prev");
}

}  // namespace scour::coupling
