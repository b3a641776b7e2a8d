#include "scour/fluid/operators.hpp"

#include "scour/fluid/kernel.hpp"
#include "gradient/registry.hpp"
#include "scour/fluid/laplacian_models.hpp"
#include "pair_batch.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace scour::fluid {

namespace {
inline double clamped_distance(double r, double l0) { return std::max(r, kMinDistanceRatio * l0); }
inline std::ptrdiff_t ssize(std::size_t n) { return static_cast<std::ptrdiff_t>(n); }
}  // namespace

template <int D>
void particle_number_density(std::span<const Vec<D>> x, const NeighbourList& nl, double re,
                             double l0, std::span<double> n_out) {
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    double n = 0;
    const auto row = nl.of(i);
    const Vec<D> xi = x[i];
    // In batches (pair_batch.hpp); a pair out of reach adds w = 0 as before.
    for (std::size_t b0 = 0; b0 < row.size(); b0 += batch::kSize) {
      const int m = static_cast<int>(std::min(row.size() - b0, static_cast<std::size_t>(batch::kSize)));
      double r2s[batch::kSize], rs[batch::kSize], ws[batch::kSize];
      for (int t = 0; t < m; ++t) r2s[t] = (x[row[b0 + static_cast<std::size_t>(t)]] - xi).squaredNorm();
      batch::weights(r2s, m, re, kMinDistanceRatio * l0, rs, ws);
      for (int t = 0; t < m; ++t) n += ws[t];
    }
    n_out[i] = n;
  }
}

template <int D>
void neighbour_count(std::span<const Vec<D>> x, const NeighbourList& nl, double re,
                     std::span<int> count_out) {
  const double re2 = re * re;
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    int c = 0;
    for (int j : nl.of(i)) c += (x[j] - x[i]).squaredNorm() < re2;
    count_out[i] = c;
  }
}

namespace {
// The unit vector from particle i towards its neighbours within re, -n̂_i = m_i/|m_i| with
// m_i = Σ_j w(|r_ij|) r_ij; false where i has no neighbour (m_i = 0).
template <int D>
bool inward_normal(std::span<const Vec<D>> x, const NeighbourList& nl, double re, std::size_t i, Vec<D>& inward) {
  inward = Vec<D>::Zero();
  for (int j : nl.of(i)) {
    const Vec<D> rij = x[j] - x[i];
    const double r = rij.norm();
    if (r > 0) inward += weight(r, re) * rij;
  }
  const double len = inward.norm();
  if (len == 0) return false;
  inward /= len;
  return true;
}

// out[i] = value(i, -n̂_i) for the moving surface particles that have a neighbour, 0 elsewhere.
template <int D, class Value>
void for_moving_surface(std::span<const Vec<D>> x, const NeighbourList& nl, double re,
                        std::span<const std::uint8_t> surface, std::span<const std::uint8_t> moving,
                        std::span<double> out, Value value) {
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    out[i] = 0.0;
    Vec<D> inward;
    if (surface[i] && moving[i] && inward_normal<D>(x, nl, re, i, inward)) out[i] = value(i, inward);
  }
}
}  // namespace

template <int D>
void surface_pressure(std::span<const Vec<D>> x, const NeighbourList& nl, double re, double l0,
                      std::span<const std::uint8_t> surface, std::span<const std::uint8_t> moving,
                      std::span<const double> density, const Vec<D>& g, std::span<double> out) {
  for_moving_surface<D>(x, nl, re, surface, moving, out, [&](std::size_t i, const Vec<D>& inward) {
    return density[i] * std::max(0.0, g.dot(inward)) * 0.5 * l0;  // -g·n̂ with n̂ = -inward
  });
}

template <int D>
void surface_pressure_extrapolated(std::span<const Vec<D>> x, const NeighbourList& nl, double re, double l0,
                                   std::span<const std::uint8_t> surface, std::span<const std::uint8_t> moving,
                                   std::span<const std::uint8_t> has_p, std::span<const double> p_last,
                                   std::span<double> out) {
  for_moving_surface<D>(x, nl, re, surface, moving, out, [&](std::size_t i, const Vec<D>& inward) {
    // Weighted least squares of p against the depth d along the inward normal.
    double sw = 0, sd = 0, sp = 0, sdd = 0, sdp = 0;
    for (int j : nl.of(i)) {
      if (!has_p[j]) continue;
      const Vec<D> rij = x[j] - x[i];
      const double r = rij.norm();
      const double w = r > 0 ? weight(r, re) : 0.0;
      if (w == 0) continue;
      const double d = rij.dot(inward), pj = p_last[j];
      sw += w, sd += w * d, sp += w * pj, sdd += w * d * d, sdp += w * d * pj;
    }
    if (sw == 0) return 0.0;
    const double var = sdd - sd * sd / sw;  // Σ w (d - d̄)²
    if (var <= 0.01 * l0 * l0 * sw) return 0.0;
    return std::max(0.0, (sdp - sd * sp / sw) / var * 0.5 * l0);
  });
}

template <int D>
void gradient(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const double> phi,
              std::span<const std::uint8_t> use, std::span<const std::uint8_t> want, double re,
              double n0, double l0, Gradient form, std::span<Vec<D>> out, bool corrected,
              std::span<Vec<D>> uncorrected) {
  // One look-up per call; the variant's pair loop is compiled for it (gradient/).
  gradients::find<D>(form)({x, nl, phi, use, want, re, n0, l0, out, corrected, uncorrected});
}

template <int D>
void divergence(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
                std::span<const std::uint8_t> want, double re, double n0, double l0,
                std::span<double> out) {
  const double re2 = re * re;
  const double coef = D / n0;
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    double s = 0;
    if (want[i]) {
      for (int j : nl.of(i)) {
        const Vec<D> rij = x[j] - x[i];
        const double r2 = rij.squaredNorm();
        if (r2 >= re2) continue;
        const double r = clamped_distance(std::sqrt(r2), l0);
        s += (u[j] - u[i]).dot(rij) / (r * r) * weight(r, re);
      }
      s *= coef;
    }
    out[i] = s;
  }
}

// The pair sum of eq. (3) on a vector field, each pair's weight scaled by scale(i, j) (1 for
// the Laplacian itself, ν_ij for the viscous term).
template <int D, class Scale>
void scaled_laplacian(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
                      std::span<const std::uint8_t> want, double re, double n0, double lambda, double l0,
                      std::span<Vec<D>> out, Laplacian form, double sum_r2w_hl, Scale scale) {
  const LaplacianModel& model = laplacian_model(form);
  const bool higher_order = model.hl_kernel;
  const double coef = model.coefficient(D, lambda, n0, sum_r2w_hl);
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Vec<D> s = Vec<D>::Zero();
    if (want[i]) {
      // In batches (pair_batch.hpp): the neighbours in reach, their weights, the sum in list order.
      batch::in_reach<D>(nl.of(i), x, x[i], re, kMinDistanceRatio * l0, higher_order, [](int) { return true; },
                         [&](const int* js, const double*, const double* ws, int m) {
                           for (int t = 0; t < m; ++t)
                             s += (u[js[t]] - u[i]) * (scale(i, static_cast<std::size_t>(js[t])) * ws[t]);
                         });
      s *= coef;
    }
    out[i] = s;
  }
}

template <int D>
void laplacian(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
               std::span<const std::uint8_t> want, double re, double n0, double lambda, double l0,
               std::span<Vec<D>> out, Laplacian form, double sum_r2w_hl) {
  scaled_laplacian<D>(x, nl, u, want, re, n0, lambda, l0, out, form, sum_r2w_hl,
                      [](std::size_t, std::size_t) { return 1.0; });
}

template <int D>
void viscous_term(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
                  std::span<const double> nu, std::span<const std::uint8_t> want, double re, double n0,
                  double lambda, double l0, std::span<Vec<D>> out, Laplacian form, double sum_r2w_hl) {
  scaled_laplacian<D>(x, nl, u, want, re, n0, lambda, l0, out, form, sum_r2w_hl, [&](std::size_t i, std::size_t j) {
    return want[j] ? 0.5 * (nu[i] + nu[j]) : nu[i];
  });
}

template <int D>
void velocity_gradient(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
                       std::span<const std::uint8_t> want, double re, double n0, double l0,
                       std::span<Mat<D>> out, bool corrected) {
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Mat<D> g = Mat<D>::Zero(), moment = Mat<D>::Zero();
    if (want[i]) {
      batch::in_reach<D>(nl.of(i), x, x[i], re, kMinDistanceRatio * l0, false, [](int) { return true; },
                         [&](const int* js, const double* rs, const double* ws, int m) {
                           for (int t = 0; t < m; ++t) {
                             const auto j = static_cast<std::size_t>(js[t]);
                             const Vec<D> rij = x[j] - x[i];
                             const double c = ws[t] / (rs[t] * rs[t]);
                             g += c * (u[j] - u[i]) * rij.transpose();
                             if (corrected) moment += c * rij * rij.transpose();
                           }
                         });
      g /= n0;
      // GC: the corrective matrix C = [(1/n0) Σ w r ⊗ r / r²]⁻¹ where it is well conditioned.
      moment /= n0;
      g = corrected && gc_well_posed<D>(moment) ? Mat<D>(g * moment.inverse()) : Mat<D>(D * g);
    }
    out[i] = g;
  }
}

template <int D>
void add_transpose_stress(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Mat<D>> grad_u,
                          std::span<const double> nu_t, std::span<const std::uint8_t> moving, double re,
                          double n0, double l0, std::span<Vec<D>> out) {
  const double coef = D / n0;
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (!moving[i]) continue;
    const Mat<D> ti = nu_t[i] * grad_u[i].transpose();
    Vec<D> s = Vec<D>::Zero();
    batch::in_reach<D>(nl.of(i), x, x[i], re, kMinDistanceRatio * l0, false,
                       [&](int j) { return moving[static_cast<std::size_t>(j)] != 0; },
                       [&](const int* js, const double* rs, const double* ws, int m) {
                         for (int t = 0; t < m; ++t) {
                           const auto j = static_cast<std::size_t>(js[t]);
                           const Vec<D> rij = x[j] - x[i];
                           s += (ws[t] / (rs[t] * rs[t])) * ((nu_t[j] * grad_u[j].transpose() - ti) * rij);
                         }
                       });
    out[i] += coef * s;
  }
}

template <int D>
void pnd_rate(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
              std::span<const std::uint8_t> want, double re, double l0, std::span<double> out) {
  const double re2 = re * re;
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    double s = 0;
    if (want[i]) {
      for (int j : nl.of(i)) {
        const Vec<D> rij = x[j] - x[i];
        const double r2 = rij.squaredNorm();
        if (r2 >= re2 || r2 == 0.0) continue;
        const double r = clamped_distance(std::sqrt(r2), l0);
        s -= re * rij.dot(u[j] - u[i]) / (r * r * r);
      }
    }
    out[i] = s;
  }
}

template <int D>
void laplacian(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const double> phi,
               std::span<const std::uint8_t> use, std::span<const std::uint8_t> want, double re,
               double n0, double lambda, double l0, std::span<double> out) {
  const double re2 = re * re;
  const double coef = 2.0 * D / (lambda * n0);
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    double s = 0;
    if (want[i]) {
      for (int j : nl.of(i)) {
        if (!use[j]) continue;
        const double r2 = (x[j] - x[i]).squaredNorm();
        if (r2 >= re2) continue;
        s += (phi[j] - phi[i]) * weight(clamped_distance(std::sqrt(r2), l0), re);
      }
      s *= coef;
    }
    out[i] = s;
  }
}

template <int D>
void shifting_displacement(std::span<const Vec<D>> x, const NeighbourList& nl,
                           std::span<const std::uint8_t> want,
                           std::span<const std::uint8_t> near_surface, double re, double n0,
                           double l0, double alpha, double max_shift, std::span<Vec<D>> out,
                           double re_normal) {
  if (re_normal <= 0) re_normal = 1.5 * re;
  const double re2 = re * re, rn2 = re_normal * re_normal;
  const double coef = 2.0 * D / n0;
  const double max2 = max_shift * max_shift;
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < ssize(x.size()); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Vec<D> d = Vec<D>::Zero();
    if (want[i]) {
      Vec<D> grad_c = Vec<D>::Zero(), moment = Vec<D>::Zero();
      for (int j : nl.of(i)) {
        const Vec<D> rij = x[j] - x[i];
        const double r2 = rij.squaredNorm();
        if (r2 >= rn2 || r2 == 0.0) continue;
        const double r = clamped_distance(std::sqrt(r2), l0);
        if (near_surface[i]) moment += weight(r, re_normal) * rij;
        if (r2 < re2) grad_c += (weight(r, re) / (r * r)) * rij;
      }
      grad_c *= coef;
      d = -(alpha * l0 * l0) * grad_c;
      if (near_surface[i]) {
        const double m = moment.norm();
        if (m > 0) {
          const Vec<D> nrm = -moment / m;
          d -= d.dot(nrm) * nrm;
        }
      }
      const double d2 = d.squaredNorm();
      if (d2 > max2) d *= max_shift / std::sqrt(d2);
    }
    out[i] = d;
  }
}

#define SCOUR_INSTANTIATE(D)                                                                      \
  template void particle_number_density<D>(std::span<const Vec<D>>, const NeighbourList&, double, \
                                           double, std::span<double>);                            \
  template void neighbour_count<D>(std::span<const Vec<D>>, const NeighbourList&, double,         \
                                   std::span<int>);                                               \
  template void surface_pressure<D>(std::span<const Vec<D>>, const NeighbourList&, double, double,  \
                                    std::span<const std::uint8_t>, std::span<const std::uint8_t>,   \
                                    std::span<const double>,                                        \
                                    const Vec<D>&, std::span<double>);                              \
  template void surface_pressure_extrapolated<D>(std::span<const Vec<D>>, const NeighbourList&, double, double, \
                                                 std::span<const std::uint8_t>, std::span<const std::uint8_t>, \
                                                 std::span<const std::uint8_t>, std::span<const double>,       \
                                                 std::span<double>);                                           \
  template void gradient<D>(std::span<const Vec<D>>, const NeighbourList&,                        \
                            std::span<const double>, std::span<const std::uint8_t>,               \
                            std::span<const std::uint8_t>, double, double, double, Gradient,      \
                            std::span<Vec<D>>, bool, std::span<Vec<D>>);                          \
  template void divergence<D>(std::span<const Vec<D>>, const NeighbourList&,                      \
                              std::span<const Vec<D>>, std::span<const std::uint8_t>, double,     \
                              double, double, std::span<double>);                                 \
  template void laplacian<D>(std::span<const Vec<D>>, const NeighbourList&,                       \
                             std::span<const Vec<D>>, std::span<const std::uint8_t>, double,      \
                             double, double, double, std::span<Vec<D>>, Laplacian, double);       \
  template void viscous_term<D>(std::span<const Vec<D>>, const NeighbourList&, std::span<const Vec<D>>,        \
                                std::span<const double>, std::span<const std::uint8_t>, double, double,      \
                                double, double, std::span<Vec<D>>, Laplacian, double);                       \
  template void velocity_gradient<D>(std::span<const Vec<D>>, const NeighbourList&, std::span<const Vec<D>>,   \
                                     std::span<const std::uint8_t>, double, double, double,                  \
                                     std::span<Mat<D>>, bool);                                                   \
  template void add_transpose_stress<D>(std::span<const Vec<D>>, const NeighbourList&,                         \
                                        std::span<const Mat<D>>, std::span<const double>,                    \
                                        std::span<const std::uint8_t>, double, double, double,               \
                                        std::span<Vec<D>>);                                                  \
  template void pnd_rate<D>(std::span<const Vec<D>>, const NeighbourList&,                        \
                            std::span<const Vec<D>>, std::span<const std::uint8_t>, double,       \
                            double, std::span<double>);                                           \
  template void laplacian<D>(std::span<const Vec<D>>, const NeighbourList&,                       \
                             std::span<const double>, std::span<const std::uint8_t>,              \
                             std::span<const std::uint8_t>, double, double, double, double,       \
                             std::span<double>);                                                 \
  template void shifting_displacement<D>(std::span<const Vec<D>>, const NeighbourList&,           \
                                         std::span<const std::uint8_t>,                           \
                                         std::span<const std::uint8_t>, double, double, double,   \
                                         double, double, std::span<Vec<D>>, double);
SCOUR_INSTANTIATE(2)
SCOUR_INSTANTIATE(3)
#undef SCOUR_INSTANTIATE

}  // namespace scour::fluid
