#include "scour/sediment/dry_scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "scour/sediment/keys.hpp"
#include "scour/sediment/probes.hpp"

namespace scour::sediment {

template <int D>
void DryScene<D>::validate() const {
  using core::require;
  require(key::grains_diameter, grains.diameter);
  require(key::grains_density, grains.density);
  require(key::grains_polydispersity, grains.polydispersity);
  require(end_time > 0.0, "end_time", end_time, "> 0 s");
  // 0: keep contact.stiffness (no softening)
  if (max_overlap != 0.0) require(key::contact_max_overlap, max_overlap);
  if (gate) require(*gate < walls.size(), "gate", static_cast<double>(*gate), "an index into walls");
  if (pour) {
    require(key::pour_rate, pour->rate);
    require(key::pour_width, pour->width);
    require(key::pour_speed, pour->speed);
  }
  require(fixed_positions.size() == fixed_diameters.size(), "fixed_diameters",
          static_cast<double>(fixed_diameters.size()), "one per fixed position");
  for (double d : fixed_diameters) require(d > 0.0, "fixed_diameters", d, "> 0 m");
  for (const auto& b : boxes) {
    require(key::grain_box_gap, b.gap);
    require(key::grain_box_jitter, b.jitter);
    require(b.jitter <= b.gap / (1.0 + b.gap) + 1e-12, key::grain_box_jitter.key, b.jitter, "<= gap / (1 + gap)");
    for (int k = 0; k < D; ++k) require(b.upper(k) > b.lower(k), "grain_box[].max", b.upper(k), "> min");
  }
  ContactParams c = contact;
  c.validate();
  sleep.validate();
  neighbours.validate();
}

template <int D>
static ContactParams resolved_contact(const DryScene<D>& s) {
  s.validate();
  ContactParams c = s.contact;
  if (s.max_overlap > 0.0) {
    const double d_max = s.grains.diameter * (1.0 + s.grains.polydispersity);
    c.stiffness = stiffness_for_overlap(sphere_mass(d_max, s.grains.density),
                                        c.impact_velocity, s.max_overlap * s.grains.diameter);
  }
  return c;
}

template <int D>
DrySimulation<D>::DrySimulation(const DryScene<D>& scene)
    : scene_(scene),
      rng_(scene.grains.seed),
      solver_(Grains<D>{}, resolved_contact(scene), scene.sleep, scene.neighbours) {
  scene_.contact = solver_.contact();
  for (const auto& w : scene_.walls) solver_.add_wall(w);
  Grains<D>& g = solver_.grains();
  const double d_max = scene_.grains.diameter * (1.0 + scene_.grains.polydispersity);
  for (std::size_t i = 0; i < scene_.fixed_positions.size(); ++i) {
    g.add(scene_.fixed_positions[i], scene_.fixed_diameters[i], scene_.grains.density, true);
  }
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (const auto& box : scene_.boxes) {
    const double a = d_max * (1.0 + box.gap);
    // row spacing along the vertical: a √3/2 for the 2D hexagonal lattice
    const double dy = D == 2 ? a * std::sqrt(3.0) / 2.0 : a;
    std::array<long, D> n;
    for (int k = 0; k < D; ++k) {
      const double step = k == kUp<D> ? dy : a;
      n[k] = std::max(1L, static_cast<long>(std::floor((box.upper(k) - box.lower(k) - a) / step)) + 1);
    }
    std::array<long, D> c{};
    for (;;) {
      Vec<D> x;
      bool inside = true;
      for (int k = 0; k < D; ++k) {
        const double step = k == kUp<D> ? dy : a;
        x(k) = box.lower(k) + 0.5 * a + static_cast<double>(c[k]) * step;
      }
      if constexpr (D == 2) {
        if (c[kUp<D>] % 2 == 1) {
          x(0) += 0.5 * a;
          inside = x(0) + 0.5 * a <= box.upper(0) + 1e-12;
        }
      }
      if (inside) {
        for (int k = 0; k < D; ++k) x(k) += box.jitter * a * u(rng_);
        g.add(x, draw_diameter(), scene_.grains.density);
      }
      int k = 0;
      while (k < D && ++c[k] == n[k]) c[k++] = 0;
      if (k == D) break;
    }
  }
  if (scene_.pour) g.reserve(g.size() + scene_.pour->count);
  solver_.grains_changed();
}

template <int D>
double DrySimulation<D>::draw_diameter() {
  const double p = scene_.grains.polydispersity;
  if (p == 0.0) return scene_.grains.diameter;
  std::uniform_real_distribution<double> u(1.0 - p, 1.0 + p);
  return scene_.grains.diameter * u(rng_);
}

template <int D>
void DrySimulation<D>::pour() {
  const PourSource<D>& src = *scene_.pour;
  if (poured_ >= src.count || solver_.time() < next_pour_) return;
  Grains<D>& g = solver_.grains();
  const double d = draw_diameter();
  Vec<D> x = src.centre;
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  x(0) += src.width * u(rng_);
  if constexpr (D == 3) x(1) += src.width * u(rng_);
  if (src.above_heap > 0.0) {
    // heap top: the highest grain that has come (nearly) to rest, so grains still
    // falling from the source do not lift it
    double top = 0.0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (g.fixed[i] || g.velocity[i].squaredNorm() > 0.01) continue;
      top = std::max(top, g.position[i](kUp<D>) + 0.5 * g.diameter[i]);
    }
    x(kUp<D>) = std::max(x(kUp<D>), top + src.above_heap + 0.5 * d);
  }
  // skip this attempt if the spot is taken (try again next step)
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double reach = 0.5 * (g.diameter[i] + d) * 1.05;
    if ((g.position[i] - x).squaredNorm() < reach * reach) return;
  }
  const std::size_t i = g.add(x, d, scene_.grains.density);
  g.velocity[i] = -src.speed * Vec<D>::Unit(kUp<D>);
  solver_.grains_changed();
  ++poured_;
  next_pour_ += 1.0 / src.rate;
}

template <int D>
bool DrySimulation<D>::step() {
  if (finished()) return false;
  if (scene_.gate && !gate_open_ && solver_.time() >= scene_.gate_time) {
    solver_.set_wall_active(*scene_.gate, false);
    gate_open_ = true;
  }
  if (scene_.pour) pour();
  solver_.step(scene_.gravity);
  return !finished();
}

template <int D>
void DrySimulation<D>::run_until(double t) {
  while (solver_.time() < t && step()) {
  }
}

template struct DryScene<2>;
template struct DryScene<3>;
template class DrySimulation<2>;
template class DrySimulation<3>;

}  // namespace scour::sediment
