#include "scour/scene/build.hpp"

#include "scour/fluid/neighbour_grid.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

namespace scour::scene {

using fluid::Kind;

void wall_line_points(const WallLine& w, double l0, std::vector<Vec3>& pts, std::vector<int>& layer) {
  const std::size_t m = w.points.size();
  // Unit normal of each segment pointing away from the fluid.
  std::vector<std::array<double, 2>> nrm(m - 1);
  for (std::size_t s = 0; s + 1 < m; ++s) {
    const double dx = w.points[s + 1][0] - w.points[s][0], dy = w.points[s + 1][1] - w.points[s][1];
    const double len = std::hypot(dx, dy);
    // Right-hand normal (dy, -dx) points to the right of travel: away from a fluid on the left.
    const double sgn = w.fluid_left ? 1.0 : -1.0;
    nrm[s] = {sgn * dy / len, -sgn * dx / len};
  }
  for (int k = 1; k <= w.layers; ++k) {
    const double d = (k - 0.5) * l0;
    std::vector<std::array<double, 2>> off(m);
    for (std::size_t v = 0; v < m; ++v) {
      std::array<double, 2> n;
      if (v == 0) n = nrm[0];
      else if (v == m - 1) n = nrm[m - 2];
      else {
        // Miter join: the offset vertex lies at distance d from both neighbouring segments.
        const auto& a = nrm[v - 1];
        const auto& b = nrm[v];
        const double c = 1.0 + a[0] * b[0] + a[1] * b[1];
        n = c > 1e-6 ? std::array<double, 2>{(a[0] + b[0]) / c, (a[1] + b[1]) / c} : a;
      }
      off[v] = {w.points[v][0] + d * n[0], w.points[v][1] + d * n[1]};
    }
    for (std::size_t s = 0; s + 1 < m; ++s) {
      const double dx = off[s + 1][0] - off[s][0], dy = off[s + 1][1] - off[s][1];
      const double len = std::hypot(dx, dy);
      const int n = std::max(1, static_cast<int>(std::lround(len / l0)));
      const bool last = s + 2 == m;
      for (int q = 0; q < n + (last ? 1 : 0); ++q) {
        const double t = static_cast<double>(q) / n;
        pts.push_back({off[s][0] + t * dx, off[s][1] + t * dy, 0.0});
        layer.push_back(k);
      }
    }
  }
}

namespace {

struct Source {
  std::string what;  // "water[0]", "tank[1]", "wall[2]"
  int line;
};

template <int D>
void add_tank(const Tank& t, double l0, fluid::Particles<D>& p, std::vector<int>& src, int tag) {
  std::array<long, 3> n{1, 1, 1};
  for (int k = 0; k < D; ++k)
    n[static_cast<std::size_t>(k)] =
        std::max(1L, std::lround((t.hi[static_cast<std::size_t>(k)] - t.lo[static_cast<std::size_t>(k)]) / l0));
  const long L = t.layers;
  const int up = D - 1;
  std::array<long, 3> lo{-L, -L, -L}, hi{0, 0, 0};
  for (int k = 0; k < D; ++k) hi[static_cast<std::size_t>(k)] = n[static_cast<std::size_t>(k)] + L - 1;
  hi[static_cast<std::size_t>(up)] = n[static_cast<std::size_t>(up)] - 1;  // open top
  if (D == 2) lo[2] = hi[2] = 0;
  for (long c = lo[2]; c <= hi[2]; ++c)
    for (long b = lo[1]; b <= hi[1]; ++b)
      for (long a = lo[0]; a <= hi[0]; ++a) {
        const std::array<long, 3> idx{a, b, c};
        long layer = 0;
        for (int k = 0; k < D; ++k) {
          const auto kk = static_cast<std::size_t>(k);
          const long i = idx[kk];
          if (i < 0) layer = std::max(layer, -i);
          else if (k != up && i >= n[kk]) layer = std::max(layer, i - n[kk] + 1);
        }
        if (layer == 0) continue;
        fluid::Vec<D> x;
        for (int k = 0; k < D; ++k)
          x[k] = t.lo[static_cast<std::size_t>(k)] + (static_cast<double>(idx[static_cast<std::size_t>(k)]) + 0.5) * l0;
        p.add(x, fluid::Vec<D>::Zero(), layer == 1 ? Kind::WallSurface : Kind::Dummy);
        src.push_back(tag);
      }
}

// Surface height of a bed at x (linear between the polyline's points).
double surface_at(const Bed& b, double x) {
  const auto& s = b.surface;
  if (x <= s.front()[0]) return s.front()[1];
  for (std::size_t k = 1; k < s.size(); ++k)
    if (x <= s[k][0]) {
      const double w = (x - s[k - 1][0]) / (s[k][0] - s[k - 1][0]);
      return (1 - w) * s[k - 1][1] + w * s[k][1];
    }
  return s.back()[1];
}

// A bed on a cell-centred lattice: columns at x0 + (i + 1/2) l0 along the surface's x range,
// rows at y0 + (j + 1/2) l0 from the lowest bottom. A site belongs to the bed when its centre
// lies between the bottom and the surface of its column.
void add_bed(const Bed& b, double l0, fluid::Particles<2>& p, std::vector<int>& src, int tag) {
  const double x0 = b.surface.front()[0];
  const long nx = std::max(1L, std::lround((b.surface.back()[0] - x0) / l0));
  std::vector<double> top(static_cast<std::size_t>(nx)), bottom(static_cast<std::size_t>(nx));
  double y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
  for (long i = 0; i < nx; ++i) {
    const double z = surface_at(b, x0 + (static_cast<double>(i) + 0.5) * l0);
    top[static_cast<std::size_t>(i)] = z;
    bottom[static_cast<std::size_t>(i)] = b.thickness > 0 ? z - b.thickness : b.base;
    y0 = std::min(y0, bottom[static_cast<std::size_t>(i)]);
    y1 = std::max(y1, z);
  }
  const double tol = 1e-9 * l0;
  auto y_of = [&](long j) { return y0 + (static_cast<double>(j) + 0.5) * l0; };
  auto in_bed = [&](long i, long j) {
    if (i < 0 || i >= nx) return false;
    const double y = y_of(j);
    return y < top[static_cast<std::size_t>(i)] - tol && y > bottom[static_cast<std::size_t>(i)] + tol;
  };
  // Open water next to a site: the neighbouring column's surface lies below the site (the
  // bed's ends are taken to lean on a wall).
  auto open_side = [&](long i, long j) {
    return i >= 0 && i < nx && y_of(j) > top[static_cast<std::size_t>(i)] - tol;
  };
  const long ny = static_cast<long>(std::ceil((y1 - y0) / l0)) + 1;
  for (long i = 0; i < nx; ++i)
    for (long j = 0; j < ny; ++j) {
      if (!in_bed(i, j)) continue;
      const bool surface = !in_bed(i, j + 1) || open_side(i - 1, j) || open_side(i + 1, j);
      p.add(fluid::Vec<2>(x0 + (static_cast<double>(i) + 0.5) * l0, y_of(j)), fluid::Vec<2>::Zero(),
            surface ? Kind::WallSurface : Kind::Dummy, fluid::flag::movable_bed);
      src.push_back(tag);
    }
}

template <int D>
void add_water(const WaterBox& b, double l0, fluid::Particles<D>& p, std::vector<int>& src, int tag) {
  std::array<long, 3> n{1, 1, 1};
  for (int k = 0; k < D; ++k)
    n[static_cast<std::size_t>(k)] =
        std::max(1L, std::lround((b.hi[static_cast<std::size_t>(k)] - b.lo[static_cast<std::size_t>(k)]) / l0));
  fluid::Vec<D> u;
  for (int k = 0; k < D; ++k) u[k] = b.velocity[static_cast<std::size_t>(k)];
  for (long c = 0; c < (D == 3 ? n[2] : 1); ++c)
    for (long bb = 0; bb < n[1]; ++bb)
      for (long a = 0; a < n[0]; ++a) {
        const std::array<long, 3> idx{a, bb, c};
        fluid::Vec<D> x;
        for (int k = 0; k < D; ++k)
          x[k] = b.lo[static_cast<std::size_t>(k)] + (static_cast<double>(idx[static_cast<std::size_t>(k)]) + 0.5) * l0;
        p.add(x, u, Kind::Water);
        src.push_back(tag);
      }
}

// The seeded perturbation of case.seed and particles.jitter (Case::seed): each water and
// sediment particle, in store order, moves by u · amplitude along each axis, u uniform in
// [-1, 1). The numbers come from a 64-bit Mersenne twister taken 53 bits at a time, so a seed
// gives the same positions with any standard library. Walls and the bed stay on their
// lattice (the erosion model's columns and slots are the lattice's).
template <int D>
void jitter_moving(std::int64_t seed, double amplitude, fluid::Particles<D>& p) {
  if (amplitude <= 0) return;
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  auto uniform = [&] { return 2.0 * (static_cast<double>(rng() >> 11) * 0x1.0p-53) - 1.0; };
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] != Kind::Water && p.kind[i] != Kind::Sediment) continue;
    for (int k = 0; k < D; ++k) p.position[i][k] += amplitude * uniform();
  }
}

}  // namespace

template <int D>
fluid::Particles<D> build_particles(const Case& c) {
  const double l0 = c.fluid.spacing;
  fluid::Particles<D> p;
  std::vector<int> src;
  std::vector<Source> sources;
  for (std::size_t i = 0; i < c.tanks.size(); ++i) {
    sources.push_back({"tank[" + std::to_string(i) + "]", c.tanks[i].line});
    add_tank<D>(c.tanks[i], l0, p, src, static_cast<int>(sources.size() - 1));
  }
  if constexpr (D == 2) {
    for (std::size_t i = 0; i < c.walls.size(); ++i) {
      sources.push_back({"wall[" + std::to_string(i) + "]", c.walls[i].line});
      std::vector<Vec3> pts;
      std::vector<int> layer;
      wall_line_points(c.walls[i], l0, pts, layer);
      for (std::size_t q = 0; q < pts.size(); ++q) {
        p.add(fluid::Vec<D>(pts[q][0], pts[q][1]), fluid::Vec<D>::Zero(),
              layer[q] == 1 ? Kind::WallSurface : Kind::Dummy);
        src.push_back(static_cast<int>(sources.size() - 1));
      }
    }
  }
  const std::size_t first_bed = p.size();
  if constexpr (D == 2) {
    for (std::size_t i = 0; i < c.beds.size(); ++i) {
      sources.push_back({"bed[" + std::to_string(i) + "]", c.beds[i].line});
      add_bed(c.beds[i], l0, p, src, static_cast<int>(sources.size() - 1));
    }
  }
  for (std::size_t i = 0; i < c.sediment_boxes.size(); ++i) {
    sources.push_back({"sediment_box[" + std::to_string(i) + "]", c.sediment_boxes[i].line});
    WaterBox b;
    b.lo = c.sediment_boxes[i].lo;
    b.hi = c.sediment_boxes[i].hi;
    // The box's lattice sites, every stride-th of them in each direction (lattice index from
    // the box's lower corner).
    const int stride = c.sediment_boxes[i].stride;
    fluid::Particles<D> sites;
    std::vector<int> site_src;
    add_water<D>(b, l0, sites, site_src, 0);
    for (std::size_t q = 0; q < sites.size(); ++q) {
      bool on = true;
      for (int k = 0; k < D; ++k) {
        const long idx = std::lround((sites.position[q][k] - b.lo[static_cast<std::size_t>(k)]) / l0 - 0.5);
        if (idx % stride != 0) on = false;
      }
      if (!on) continue;
      p.add(sites.position[q], fluid::Vec<D>::Zero(), Kind::Sediment);
      src.push_back(static_cast<int>(sources.size() - 1));
    }
  }
  const std::size_t first_water = p.size();
  for (std::size_t i = 0; i < c.water.size(); ++i) {
    sources.push_back({"water[" + std::to_string(i) + "]", c.water[i].line});
    add_water<D>(c.water[i], l0, p, src, static_cast<int>(sources.size() - 1));
  }
  const std::string origin = c.file.string();
  if (p.size() == first_water) throw CaseError(origin + ": the case makes no water particle");

  // Overlap: a water or bed particle closer than half a spacing to any other particle.
  fluid::NeighbourGrid<D> grid;
  fluid::Vec<D> lo = p.position[0], hi = p.position[0];
  for (const auto& x : p.position) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  grid.build(std::span<const fluid::Vec<D>>(p.position), 0.5 * l0, lo, hi);
  // Sediment boxes displace the water: a water site on a grain is not filled.
  std::vector<std::uint8_t> keep(p.size(), 1);
  bool displaced = false;
  for (std::size_t i = first_water; i < p.size(); ++i)
    for (int j : grid.list().of(i))
      if (p.kind[static_cast<std::size_t>(j)] == Kind::Sediment) keep[i] = 0, displaced = true;
  for (std::size_t i = first_bed; i < p.size(); ++i) {
    if (!keep[i]) continue;
    std::size_t count = 0;
    int other = -1;
    for (int j : grid.list().of(i))
      if (keep[static_cast<std::size_t>(j)]) ++count, other = j;
    if (count == 0) continue;
    const int nb[1] = {other};
    const Source& a = sources[static_cast<std::size_t>(src[i])];
    const Source& b = sources[static_cast<std::size_t>(src[static_cast<std::size_t>(nb[0])])];
    throw CaseError(origin + ":" + std::to_string(a.line) + ": " + a.what + " overlaps " + b.what +
                    " (line " + std::to_string(b.line) +
                    "): particles closer than half a spacing; move it off the wall, bed or other box");
  }
  // An inflow generates its columns at x + l0/2, rows base + (j + 1/2) l0: none of them may
  // lie inside a wall or the bed: within 0.75 l0 of a wall or bed particle (any point inside
  // a lattice is within 0.71 l0 of one; a row above a wall face is a spacing from it).
  if constexpr (D == 2) {
    for (std::size_t k = 0; k < c.inflows.size(); ++k) {
      const auto& in = c.inflows[k];
      const int rows = std::max(1, static_cast<int>(std::lround(in.depth / l0)));
      for (int j = 0; j < rows; ++j) {
        const fluid::Vec<2> x(in.x + 0.5 * l0, in.base + (j + 0.5) * l0);
        for (std::size_t i = 0; i < p.size(); ++i) {
          if (fluid::moves(p.kind[i]) || (p.position[i] - x).norm() >= 0.75 * l0) continue;
          const Source& b = sources[static_cast<std::size_t>(src[i])];
          throw CaseError(origin + ": inflow[" + std::to_string(k) + "]: its inlet overlaps " + b.what + " (line " +
                          std::to_string(b.line) + "): move base or depth off the wall or bed");
        }
      }
    }
  }
  if (displaced) p.compact(keep);
  jitter_moving(c.seed, c.jitter * l0, p);
  return p;
}

template fluid::Particles<2> build_particles<2>(const Case&);
template fluid::Particles<3> build_particles<3>(const Case&);

}  // namespace scour::scene
