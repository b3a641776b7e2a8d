#include "scour/coupling/erosion.hpp"

#include "scour/coupling/keys.hpp"

#include "scour/fluid/kernel.hpp"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/linear_least_squares_fitting_2.h>
#include <boost/iterator/transform_iterator.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace scour::coupling {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;

struct ToPoint {
  Kernel::Point_2 operator()(const Vec2& x) const { return {x[0], x[1]}; }
};
}  // namespace

void ErosionParams::validate() const {
  using core::require;
  require(key::erosion_shear_velocity, u_bcr);
  require(key::erosion_impact_velocity, v_bcr);
  require(key::erosion_shear_steps, shear_steps);
  require(key::erosion_impact_steps, impact_steps);
  require(key::erosion_shear_window, shear_window);
  require(key::erosion_impact_window, impact_window);
  require(key::erosion_sample_interval, sample_interval);
  require(key::erosion_re_velocity, re_velocity);
  require(key::erosion_re_slope, re_slope);
  require(key::erosion_re_expose, re_expose);
}

// A window of span T holds the samples at t - T, ..., t (T / tau + 1 of them, T rounded to
// whole intervals), as N_k + 1 steps span N_k Δt. The ranges keep this at most 1e6 + 1.
int ErosionParams::shear_samples() const {
  return window == WindowMode::Steps ? shear_steps + 1 : static_cast<int>(std::lround(shear_window / sample_interval)) + 1;
}
int ErosionParams::impact_samples() const {
  return window == WindowMode::Steps ? impact_steps + 1 : static_cast<int>(std::lround(impact_window / sample_interval)) + 1;
}

double local_bed_slope(std::span<const Vec2> pts) {
  if (pts.size() < 2) return 0.0;
  Kernel::Line_2 line;
  Kernel::Point_2 centroid;
  const auto first = boost::make_transform_iterator(pts.begin(), ToPoint{});
  const auto last = boost::make_transform_iterator(pts.end(), ToPoint{});
  CGAL::linear_least_squares_fitting_2(first, last, line, centroid, CGAL::Dimension_tag<0>());
  auto d = line.to_vector();
  double dx = d.x(), dy = d.y();
  if (dx < 0 || (dx == 0 && dy < 0)) dx = -dx, dy = -dy;  // tangent towards +x
  return std::atan2(-dy, dx);  // > 0 where the bed descends towards +x
}

NearBedVelocity near_bed_velocity(double theta, std::span<const Vec2> u) {
  NearBedVelocity r;
  if (u.empty()) return r;
  Vec2 mean = Vec2::Zero();
  for (const auto& v : u) mean += v;  // eq. (8): w_u = w_v = 1 inside r_e
  mean /= static_cast<double>(u.size());
  const double c = std::cos(theta), s = std::sin(theta);
  r.u_b = mean[0] * c - mean[1] * s;  // eq. (6)
  r.v_b = mean[0] * s + mean[1] * c;  // eq. (7)
  r.count = static_cast<int>(u.size());
  return r;
}

bool shear_pickup(double u_b_mean, const ErosionParams& e) {
  return (e.shear_absolute ? std::abs(u_b_mean) : u_b_mean) > e.u_bcr;  // eq. (9)
}

bool impact_pickup(double now, double earlier, const ErosionParams& e) {
  return now - earlier > e.v_bcr;  // eq. (11): a deceleration of flow towards the bed is > 0
}

double ring_mean(std::span<const double> ring, long count, int n, int skip_newest) {
  const long cap = static_cast<long>(ring.size());
  const long end = count - skip_newest;                  // one past the newest value used
  const long begin = std::max({0L, end - n, count - cap});  // older values are overwritten
  if (end <= begin) return 0.0;
  double sum = 0;
  for (long k = begin; k < end; ++k) sum += ring[static_cast<std::size_t>(k % cap)];
  return sum / static_cast<double>(end - begin);
}

ErosionModel::ErosionModel(const ErosionParams& e, double spacing, const fluid::Particles<2>& p)
    : e_(e), l0_(spacing) {
  e_.validate();
  bed_ = MovableBed(p, spacing, std::max(e_.re_slope, e_.re_expose) * spacing);
  nu_ = e_.shear_samples();
  nv_ = e_.impact_samples();
  skip_ = e_.impact_difference == ImpactDifference::Window ? nv_ : 1;
  cap_u_ = nu_;
  cap_v_ = 2 * nv_;  // the window and the one before it, eq. (11)
  resize_slots();
}

// Per-slot state for every slot (new slots start empty).
void ErosionModel::resize_slots() {
  const std::size_t n = bed_.slots();
  ring_u_.resize(n * static_cast<std::size_t>(cap_u_), 0.0);
  ring_v_.resize(n * static_cast<std::size_t>(cap_v_), 0.0);
  samples_.resize(n, 0);
  theta_.resize(n, 0.0);
  flow_.resize(n, Vec2::Zero());
  pick_.resize(n, Pick::None);
  last_u_.resize(n, 0.0);
  last_v_.resize(n, 0.0);
  has_last_.resize(n, 0);
  covered_.resize(n, 0);
}

void ErosionModel::forget(std::size_t s) {
  samples_[s] = 0;
  has_last_[s] = 0;
}

ErosionModel::Pick ErosionModel::sample(std::size_t s, double u_b, double v_b) {
  const long c = samples_[s];
  const std::span<double> ru(ring_u_.data() + s * static_cast<std::size_t>(cap_u_), static_cast<std::size_t>(cap_u_));
  const std::span<double> rv(ring_v_.data() + s * static_cast<std::size_t>(cap_v_), static_cast<std::size_t>(cap_v_));
  ru[static_cast<std::size_t>(c % cap_u_)] = u_b;
  rv[static_cast<std::size_t>(c % cap_v_)] = v_b;
  const long count = c + 1;
  samples_[s] = count;

  // Eq. (10), causal window: the mean of the last nu_ (nv_) samples.
  const bool shear = (!e_.full_window || count >= nu_) && shear_pickup(ring_mean(ru, count, nu_), e_);
  const bool impact = count > skip_ && (!e_.full_window || count >= skip_ + nv_) &&
                      impact_pickup(ring_mean(rv, count, nv_), ring_mean(rv, count, nv_, skip_), e_);
  return shear ? Pick::Shear : impact ? Pick::Impact : Pick::None;
}

void ErosionModel::update_slopes(const fluid::Particles<2>& p) {
  const double r2 = e_.re_slope * e_.re_slope * l0_ * l0_ * (1 + 1e-9);
  const auto n = static_cast<std::ptrdiff_t>(bed_.slots());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ss = 0; ss < n; ++ss) {
    const int s = static_cast<int>(ss);
    const int i = bed_.index(s);
    if (i < 0 || p.kind[static_cast<std::size_t>(i)] != fluid::Kind::WallSurface) continue;
    auto& pts = scratch_[static_cast<std::size_t>(omp_get_thread_num())];
    pts.clear();
    pts.push_back(bed_.position(s));
    for (int t : bed_.neighbours(s)) {
      const int j = bed_.index(t);
      if (j < 0 || p.kind[static_cast<std::size_t>(j)] != fluid::Kind::WallSurface) continue;
      if ((bed_.position(t) - bed_.position(s)).squaredNorm() <= r2) pts.push_back(bed_.position(t));
    }
    double theta = local_bed_slope(pts);
    if (e_.normal == BedNormal::Water) {
      // The normal (sin θ, cos θ) must point away from the bed particles (surface and inner)
      // around: on a vertical or overhanging face the upward normal points into the sand.
      Vec2 centroid = Vec2::Zero();
      int n_bed = 0;
      for (int t : bed_.neighbours(s)) {
        if (bed_.index(t) < 0 || (bed_.position(t) - bed_.position(s)).squaredNorm() > r2) continue;
        centroid += bed_.position(t);
        ++n_bed;
      }
      if (n_bed > 0) {
        const Vec2 out = bed_.position(s) - centroid / n_bed;
        if (out[0] * std::sin(theta) + out[1] * std::cos(theta) < 0) theta += theta > 0 ? -std::numbers::pi : std::numbers::pi;
      }
    }
    theta_[static_cast<std::size_t>(s)] = theta;
  }
  slopes_dirty_ = false;
}

ErosionReport ErosionModel::apply(fluid::Particles<2>& p, const fluid::NeighbourList& list, double time, double dt) {
  ErosionReport rep;
  if (bed_.empty()) return rep;
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  if (scratch_.size() < threads) {
    scratch_.resize(threads);
    for (auto& s : scratch_) s.reserve(64);
  }
  bed_.locate(p);
  rewet(p, list, rep);
  if (slopes_dirty_) update_slopes(p);

  // Time mode: this step samples at k tau for k = first .. first + taken - 1, the sample times
  // in (t0, time] (a sample time within round-off of the step's end, 1e-9 tau, is this step's:
  // the simulation's time is a sum of steps). A call that does not continue the last one (the
  // first, or after calls were skipped) starts the clock afresh at t0 and holds every slot's
  // value.
  const bool timed = e_.window == WindowMode::Time;
  const double tau = e_.sample_interval, t0 = time - dt, eps = 1e-9 * tau;
  long first = 0, taken = 0;
  bool continues = false;
  if (timed) {
    continues = next_sample_ >= 0 && std::abs(t0 - last_time_) <= eps;
    first = continues ? next_sample_ : std::max(0L, static_cast<long>(std::floor(t0 / tau)));
    if (!continues)
      while (static_cast<double>(first) * tau <= t0 + eps) ++first;  // the first sample time after t0
    long last = first - 1;
    while (static_cast<double>(last + 1) * tau <= time + eps) ++last;
    taken = last - first + 1;
  }

  const double rv2 = e_.re_velocity * e_.re_velocity * l0_ * l0_;
  const auto n = static_cast<std::ptrdiff_t>(bed_.slots());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ss = 0; ss < n; ++ss) {
    const auto s = static_cast<std::size_t>(ss);
    pick_[s] = Pick::None;
    const int ii = bed_.index(static_cast<int>(s));
    if (ii < 0) continue;
    const auto i = static_cast<std::size_t>(ii);
    if (p.kind[i] != fluid::Kind::WallSurface) continue;
    auto& u = scratch_[static_cast<std::size_t>(omp_get_thread_num())];
    u.clear();
    for (int j : list.of(i)) {
      const auto jj = static_cast<std::size_t>(j);
      if (p.kind[jj] == fluid::Kind::Water && (p.position[jj] - p.position[i]).squaredNorm() <= rv2)
        u.push_back(p.velocity[jj]);
    }
    const NearBedVelocity nb = near_bed_velocity(theta_[s], u);
    Vec2 mean = Vec2::Zero();
    for (const auto& v : u) mean += v;
    flow_[s] = u.empty() ? mean : Vec2(mean / static_cast<double>(u.size()));

    if (!timed) {
      pick_[s] = sample(s, nb.u_b, nb.v_b);
      continue;
    }
    // The value at sample time tk: linear between (t0, last) and (time, now); exactly now at
    // tk = time.
    const bool interpolate = continues && has_last_[s];
    for (long k = first; k < first + taken && pick_[s] == Pick::None; ++k) {
      const double w = interpolate ? std::min(1.0, (time - static_cast<double>(k) * tau) / dt) : 0.0;  // of last
      const double ub = w > 0 ? nb.u_b + w * (last_u_[s] - nb.u_b) : nb.u_b;
      const double vb = w > 0 ? nb.v_b + w * (last_v_[s] - nb.v_b) : nb.v_b;
      pick_[s] = sample(s, ub, vb);
    }
    last_u_[s] = nb.u_b;
    last_v_[s] = nb.v_b;
    has_last_[s] = 1;
  }
  if (timed) {
    next_sample_ = first + taken;
    last_time_ = time;
  }

  for (std::size_t s = 0; s < pick_.size(); ++s) {
    if (pick_[s] == Pick::None) continue;
    release(p, static_cast<int>(s), e_.release == ReleaseVelocity::Flow ? flow_[s] : Vec2::Zero(), rep);
    (pick_[s] == Pick::Shear ? rep.picked_shear : rep.picked_impact)++;
  }
  if (rep.picked_shear + rep.picked_impact > 0) bed_.locate(p);  // picked particles are no longer bed
  total_shear_ += rep.picked_shear;
  total_impact_ += rep.picked_impact;
  return rep;
}

void ErosionModel::release(fluid::Particles<2>& p, int slot, const Vec2& velocity, ErosionReport& rep) {
  const auto i = static_cast<std::size_t>(bed_.index(slot));
  p.kind[i] = fluid::Kind::Sediment;  // E_i = 3: released into the flow
  p.flags[i] = static_cast<std::uint8_t>(p.flags[i] & ~fluid::flag::movable_bed);
  p.velocity[i] = velocity;
  expose(p, slot, rep);
  slopes_dirty_ = true;
}

void ErosionModel::add_slot(std::int64_t id, const Vec2& x) {
  bed_.add_slot(id, x);
  resize_slots();
}

int ErosionModel::resettle(fluid::Particles<2>& p, std::size_t i, const fluid::NeighbourList& list, double re_pnd,
                           double n0, double cover_ratio) {
  const int s = bed_.slot_of(p.id[i]);
  if (s < 0) return 0;
  near_.clear();
  for (int j : list.of(i)) {
    const int t = bed_.slot_of(p.id[static_cast<std::size_t>(j)]);
    if (t >= 0) near_.push_back(t);
  }
  bed_.move_slot(s, p.position[i], near_, std::max(e_.re_slope, e_.re_expose) * l0_);
  forget(static_cast<std::size_t>(s));
  slopes_dirty_ = true;

  // Cover check of the bed surface particles around the new one (eq. 5 over fixed particles).
  const double re = re_pnd * l0_;
  auto fixed_pnd = [&](std::size_t j) {
    double n = 0;
    for (int k : list.of(j)) {
      const auto kk = static_cast<std::size_t>(k);
      if (fluid::moves(p.kind[kk])) continue;  // water and grains do not cover
      const double r = (p.position[kk] - p.position[j]).norm();
      if (r < re) n += fluid::weight(std::max(r, fluid::kMinDistanceRatio * l0_), re);
    }
    return n;
  };
  // A surface particle with water closer than 1.5 spacings is still exposed, however many
  // fixed particles surround it: water caught in a pocket between a resettled grain and the
  // bed lies against it. Made a dummy, it would hold no pressure, nothing would keep that
  // water out of the bed, and it would drift into the lattice until the PND limit stopped
  // the run (seen in backfill: 5.09 n0, the water 0.07 l0 from an inner particle).
  int covered = 0;
  for (int j : list.of(i)) {
    const auto jj = static_cast<std::size_t>(j);
    if (p.kind[jj] != fluid::Kind::WallSurface || !(p.flags[jj] & fluid::flag::movable_bed)) continue;
    if ((p.position[jj] - p.position[i]).norm() >= re) continue;
    if (water_within(p, list, jj, p.position[jj])) continue;  // still exposed: water lies against it
    if (fixed_pnd(jj) >= cover_ratio * n0) {
      p.kind[jj] = fluid::Kind::Dummy;
      const int t = bed_.slot_of(p.id[jj]);
      if (t >= 0) covered_[static_cast<std::size_t>(t)] = 1;
      ++covered;
    }
  }
  return covered;
}

bool ErosionModel::water_within(const fluid::Particles<2>& p, const fluid::NeighbourList& list, std::size_t j,
                                const Vec2& x) const {
  const double exposed2 = kExposedToWater * kExposedToWater * l0_ * l0_;
  for (int k : list.of(j)) {
    const auto kk = static_cast<std::size_t>(k);
    if (p.kind[kk] == fluid::Kind::Water && (p.position[kk] - x).squaredNorm() < exposed2) return true;
  }
  return false;
}

bool ErosionModel::any_covered() const {
  return std::find(covered_.begin(), covered_.end(), std::uint8_t{1}) != covered_.end();
}

ErosionReport ErosionModel::rewet_only(fluid::Particles<2>& p, const fluid::NeighbourList& list) {
  ErosionReport rep;
  if (!any_covered()) return rep;
  bed_.locate(p);
  rewet(p, list, rep);
  return rep;
}

// The same rule later: a particle the cover check made a dummy is exposed again once water
// reaches it (a grain that rejoined the bed over it and a neighbour can leave a pocket of one
// cell whose floor it is; water that gets in finds no pressure under it and sinks into the
// lattice until the PND limit stops the run: seen in the seawall case, dem mode, 10 mm).
void ErosionModel::rewet(fluid::Particles<2>& p, const fluid::NeighbourList& list, ErosionReport& rep) {
  for (std::size_t s = 0; s < covered_.size(); ++s) {
    if (!covered_[s]) continue;
    const int i = bed_.index(static_cast<int>(s));
    if (i < 0 || p.kind[static_cast<std::size_t>(i)] != fluid::Kind::Dummy) {  // exposed by (13), or picked
      covered_[s] = 0;
      continue;
    }
    // A dummy has no row of its own in the list: the water near it is in the rows of the bed
    // particles around it that are not dummies (within 2.1 l0 of it, their rows reach 3.1 l0).
    const Vec2 xi = p.position[static_cast<std::size_t>(i)];
    const auto nb = bed_.neighbours(static_cast<int>(s));
    const bool wet = std::any_of(nb.begin(), nb.end(), [&](int t) {
      const int j = bed_.index(t);
      return j >= 0 && p.kind[static_cast<std::size_t>(j)] != fluid::Kind::Dummy &&
             water_within(p, list, static_cast<std::size_t>(j), xi);
    });
    if (!wet) continue;
    p.kind[static_cast<std::size_t>(i)] = fluid::Kind::WallSurface;
    forget(s);
    covered_[s] = 0;
    slopes_dirty_ = true;
    ++rep.rewetted;
    ++total_rewetted_;
  }
}

// Eq. (13): the bed dummies within r_e·d of a picked particle become surface particles, with
// empty averaging windows. Fixed walls are not in the bed and never change.
void ErosionModel::expose(fluid::Particles<2>& p, int slot, ErosionReport& rep) {
  const double r2 = e_.re_expose * e_.re_expose * l0_ * l0_ * (1 + 1e-9);
  for (int t : bed_.neighbours(slot)) {
    const int j = bed_.index(t);
    if (j < 0 || p.kind[static_cast<std::size_t>(j)] != fluid::Kind::Dummy) continue;
    if ((bed_.position(t) - bed_.position(slot)).squaredNorm() > r2) continue;
    p.kind[static_cast<std::size_t>(j)] = fluid::Kind::WallSurface;
    forget(static_cast<std::size_t>(t));
    ++rep.exposed;
  }
}

ErosionModel::State ErosionModel::state() const {
  return {ring_u_,  ring_v_, samples_,     next_sample_,  last_time_,    last_u_,  last_v_,
          has_last_, theta_, flow_,        slopes_dirty_, total_shear_, total_impact_, covered_, total_rewetted_, bed_.state()};
}

void ErosionModel::set_state(State s) {
  std::copy(s.ring_u.begin(), s.ring_u.end(), ring_u_.begin());
  std::copy(s.ring_v.begin(), s.ring_v.end(), ring_v_.begin());
  samples_.assign(s.samples.begin(), s.samples.end());
  next_sample_ = s.next_sample;
  last_time_ = s.last_time;
  std::copy(s.last_u.begin(), s.last_u.end(), last_u_.begin());
  std::copy(s.last_v.begin(), s.last_v.end(), last_v_.begin());
  std::copy(s.has_last.begin(), s.has_last.end(), has_last_.begin());
  std::copy(s.theta.begin(), s.theta.end(), theta_.begin());
  std::copy(s.flow.begin(), s.flow.end(), flow_.begin());
  slopes_dirty_ = s.slopes_dirty;
  total_shear_ = s.total_shear;
  total_impact_ = s.total_impact;
  covered_ = std::move(s.covered);
  total_rewetted_ = s.total_rewetted;
  bed_.set_state(std::move(s.bed));
}

}  // namespace scour::coupling
