// The grain contact, composed of three orthogonal parts (MercuryDPM's idea):
//   normal law      LinearSpringDashpot | HertzTsuji       -> F_n (scalar, along n)
//   tangential law  CoulombSpring (Cundall–Strack spring, Luding's truncation)
//   rolling law     RollingEpsd  (Ai et al. 2011, model C)
// contact_force() combines them for one contact. Everything here is a small pure
// function of the contact's state so it can be tested alone. docs/dem.md §2.
#pragma once

#include <cmath>
#include <stdexcept>

#include "scour/sediment/contact_params.hpp"
#include "scour/sediment/vector.hpp"

namespace scour::sediment {

// Per-contact constants, computed once when the contact enters the neighbour list.
struct PairConstants {
  double mass = 0.0;    // m* (kg): reduced mass, or the grain's mass against a wall/fixed grain
  double radius = 0.0;  // R* (m): reduced radius, or the grain's radius against a wall
  double roll_inertia = 0.0;  // I_r (kg m²) of Ai et al. (2011) eq. (14)
  // linear law
  double kn = 0.0, cn = 0.0, kt = 0.0, ct = 0.0;
  // Hertz law
  double hertz_k = 0.0;  // (4/3) E* sqrt(R*)
  double e_eff = 0.0;    // E*
  double g_eff = 0.0;    // G*
  double beta = 0.0;     // ln e / sqrt(ln² e + π²)  (≤ 0)
};

PairConstants pair_constants(const ContactParams& p, double mass_eff, double radius_eff,
                             double roll_inertia);

// The history a contact carries from step to step (and across neighbour rebuilds).
template <int D>
struct ContactHistory {
  Vec<D> slip = Vec<D>::Zero();   // ξ: tangential spring elongation (m)
  Spin<D> roll = Spin<D>::Zero(); // θ_r: relative rolling rotation (rad)
};

// Geometry and relative motion of one contact, seen from grain i.
template <int D>
struct ContactKinematics {
  Vec<D> n;         // unit normal, from the partner towards i
  double overlap;   // δ > 0 (m)
  Vec<D> v_rel;     // velocity of i's contact point relative to the partner's (m/s),
                    // at the end of the step (predicted): drives the dashpots
  Spin<D> w_rel;    // ω_i − ω_partner (rad/s), predicted
  Vec<D> v_inc;     // the same at mid-step: v_inc dt is the step's relative displacement
  Spin<D> w_inc;    // mid-step ω_i − ω_partner: w_inc dt is the step's relative rotation
  double arm_i;     // lever arm from i's centre to the contact point (m)
  double arm_j;     // same for the partner (0 for a wall)
};

template <int D>
struct ContactForce {
  Vec<D> force_i = Vec<D>::Zero();    // on i; the partner gets −force_i
  Spin<D> torque_i = Spin<D>::Zero();
  Spin<D> torque_j = Spin<D>::Zero();
  double normal = 0.0;                // signed F_n (> 0 repulsive)
};

// ---- normal laws ----------------------------------------------------------------

struct NormalResult {
  double force;   // F_n, positive repulsive (may be slightly tensile at the end of a
                  // damped linear contact: no clamp, so that e is exact)
  double kt, ct;  // tangential spring and dashpot for this overlap
  double kr;      // rolling stiffness scale k_n-equivalent (see RollingEpsd)
};

struct LinearSpringDashpot {
  // F_n = k_n δ − c_n v_n   (v_n > 0 separating)
  static NormalResult force(const PairConstants& c, double overlap, double vn) {
    return {c.kn * overlap - c.cn * vn, c.kt, c.ct, c.kn};
  }
};

struct HertzTsuji {
  // F_n = (4/3) E* sqrt(R*) δ^{3/2} + 2 sqrt(5/6) β sqrt(S_n m*) v_n,  S_n = 2 E* sqrt(R* δ)
  // k_t = S_t = 8 G* sqrt(R* δ), c_t = −2 sqrt(5/6) β sqrt(S_t m*)   (Tsuji et al. 1992,
  // the form used by LIGGGHTS' hertz/mindlin)
  static NormalResult force(const PairConstants& c, double overlap, double vn) {
    const double sqrt_rd = std::sqrt(c.radius * overlap);
    const double sn = 2.0 * c.e_eff * sqrt_rd;
    const double st = 8.0 * c.g_eff * sqrt_rd;
    constexpr double k56 = 1.8257418583505538;  // 2 sqrt(5/6)
    const double cn = -k56 * c.beta * std::sqrt(sn * c.mass);
    const double ct = -k56 * c.beta * std::sqrt(st * c.mass);
    return {c.hertz_k * overlap * std::sqrt(overlap) - cn * vn, st, ct, sn};
  }
};

// ---- tangential law -------------------------------------------------------------

struct CoulombSpring {
  // Spring ξ with dashpot, F_t = −k_t ξ − c_t u_t, limited to |F_t| ≤ μ |F_n|. When the
  // limit is reached the spring is truncated so that k_t ξ = −(F_t + c_t u_t)
  // (Luding 2008, Granular Matter 10:235). ξ is first rotated into the current
  // tangent plane, keeping its length, then grows by the step's tangential
  // displacement u_inc dt; u_t is the end-of-step tangential velocity.
  template <int D>
  static Vec<D> force(double kt, double ct, double mu, double fn, const Vec<D>& n,
                      const Vec<D>& u_inc, const Vec<D>& ut, double dt, Vec<D>& xi) {
    const double len2 = xi.squaredNorm();
    if (len2 > 0.0) {
      Vec<D> r = xi - xi.dot(n) * n;
      const double rl2 = r.squaredNorm();
      xi = rl2 > 0.0 ? Vec<D>(r * std::sqrt(len2 / rl2)) : Vec<D>(Vec<D>::Zero());
    }
    xi += u_inc * dt;
    Vec<D> ft = -kt * xi - ct * ut;
    const double limit = mu * std::abs(fn);
    const double f2 = ft.squaredNorm();
    if (f2 > limit * limit) {
      ft *= limit / std::sqrt(f2);
      xi = -(ft + ct * ut) / kt;
    }
    return ft;
  }
};

// ---- rolling law ----------------------------------------------------------------

struct RollingEpsd {
  // Elastic–plastic spring–dashpot rolling resistance (Ai, Chen, Rotter & Ooi 2011,
  // Powder Technol. 206:269, model C):
  //   k_r = 2.25 k_n μ_r² R*²,  M_r^k = −k_r θ_r (θ_r += ω_r dt), |M_r^k| ≤ μ_r R* |F_n|,
  //   M_r^d = −η_r 2 sqrt(I_r k_r) ω_r, switched off at full mobilisation.
  template <int D>
  static Spin<D> torque(double kn, double mu_r, double eta_r, const PairConstants& c,
                        double fn, const Vec<D>& n, const Spin<D>& w_inc,
                        const Spin<D>& w_rel, double dt, Spin<D>& theta) {
    const double kr = 2.25 * kn * mu_r * mu_r * c.radius * c.radius;
    if (!(kr > 0.0)) {
      theta.setZero();
      return Spin<D>::Zero();
    }
    const Spin<D> wr = rolling_part<D>(w_rel, n);
    const Spin<D> wi = rolling_part<D>(w_inc, n);
    if constexpr (D == 3) {
      const double len2 = theta.squaredNorm();
      if (len2 > 0.0) {
        Spin<D> r = rolling_part<D>(theta, n);
        const double rl2 = r.squaredNorm();
        theta = rl2 > 0.0 ? Spin<D>(r * std::sqrt(len2 / rl2)) : Spin<D>(Spin<D>::Zero());
      }
    }
    theta += wi * dt;
    Spin<D> mk = -kr * theta;
    const double limit = mu_r * c.radius * std::abs(fn);
    const double m2 = mk.squaredNorm();
    if (m2 > limit * limit) {
      mk *= limit / std::sqrt(m2);
      theta = -mk / kr;
      return mk;
    }
    const double cr = eta_r * 2.0 * std::sqrt(c.roll_inertia * kr);
    return mk - cr * wr;
  }
};

// ---- the composed contact -------------------------------------------------------

// The normal laws by ContactParams::normal (kNormalLawNames names them): calls f with the
// law's type once, so that the caller's contact loop is compiled for that law (no branch on
// it per contact). A new law: its type above, its value in NormalLaw and kNormalLawNames,
// and its line here.
template <class F>
decltype(auto) with_normal_law(NormalLaw law, F&& f) {
  switch (law) {
    case NormalLaw::linear: return f(LinearSpringDashpot{});
    case NormalLaw::hertz: return f(HertzTsuji{});
  }
  throw std::logic_error("no normal contact law registered for this NormalLaw value");
}

// One contact with the normal law Normal (p.normal is not read).
template <int D, class Normal>
inline ContactForce<D> contact_force(const ContactParams& p, const PairConstants& c,
                                     const ContactKinematics<D>& k, double dt,
                                     ContactHistory<D>& h) {
  const double vn = k.v_rel.dot(k.n);
  const NormalResult nr = Normal::force(c, k.overlap, vn);
  ContactForce<D> out;
  out.normal = nr.force;
  const Vec<D> ut = k.v_rel - vn * k.n;
  const Vec<D> ui = k.v_inc - k.v_inc.dot(k.n) * k.n;
  const Vec<D> ft =
      CoulombSpring::force<D>(nr.kt, nr.ct, p.friction, nr.force, k.n, ui, ut, dt, h.slip);
  out.force_i = nr.force * k.n + ft;
  // lever arms −arm_i n (on i) and +arm_j n (on the partner, which feels −ft)
  const Spin<D> m = moment<D>(k.n, ft);
  out.torque_i = -k.arm_i * m;
  out.torque_j = -k.arm_j * m;
  if (p.rolling == RollingLaw::epsd && p.rolling_friction > 0.0) {
    const Spin<D> mr = RollingEpsd::torque<D>(nr.kr, p.rolling_friction, p.rolling_damping, c,
                                               nr.force, k.n, k.w_inc, k.w_rel, dt, h.roll);
    out.torque_i += mr;
    out.torque_j -= mr;
  }
  return out;
}

// One contact with the normal law p.normal.
template <int D>
inline ContactForce<D> contact_force(const ContactParams& p, const PairConstants& c,
                                     const ContactKinematics<D>& k, double dt,
                                     ContactHistory<D>& h) {
  return with_normal_law(p.normal, [&](auto law) { return contact_force<D, decltype(law)>(p, c, k, dt, h); });
}

}  // namespace scour::sediment
