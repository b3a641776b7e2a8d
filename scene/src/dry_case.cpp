// Dry granular cases: read the grain, contact, pour and probe keys and build the DEM scene.
#include "dry_case_reader.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace scour::scene {

namespace {
using V2 = sediment::Vec<2>;
V2 v2(const Vec3& a) { return V2(a[0], a[1]); }
}  // namespace

void read_contact(Scope& root, sediment::ContactParams& contact, double& max_overlap) {
  Scope k = root.section("contact");
  contact.restitution = k.number("restitution");
  contact.friction = k.number("friction");
  contact.rolling_friction = k.number("rolling_friction");
  contact.rolling_damping = k.number("rolling_damping");
  contact.stiffness_ratio = k.number("stiffness_ratio");
  contact.dt_fraction = k.number("dt_fraction");
  contact.impact_velocity = k.number("impact_velocity");
  max_overlap = k.number("max_overlap");
}

// The most lattice sites of grain diameter a dry case's geometry may span (a rough floor and
// grain boxes are lattices of it).
constexpr double kMaxDryGrainSites = 1e8;

DryCase read_dry_case(Scope& root, Case& c, const std::string& origin) {
  if (c.dimension != 2) root.section("case").fail("dimension", "dry granular cases are 2D only");
  DryCase d;
  auto& s = d.scene;
  const double l0 = c.fluid.spacing;

  Scope g = root.section("grains");
  s.grains.diameter = g.number_or("diameter", l0);
  s.grains.density = g.number("density");
  s.grains.polydispersity = g.number("polydispersity");
  s.grains.seed = static_cast<std::uint64_t>(g.integer("seed"));
  const bool rough = g.boolean("rough_floor");

  read_contact(root, s.contact, s.max_overlap);

  // A grain so small against the geometry that its lattice (the rough floor, the boxes) would
  // exhaust the memory is refused here, as particles.spacing is for a fluid case.
  {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    auto take = [&](double x, double y) {
      lo[0] = std::min(lo[0], x), lo[1] = std::min(lo[1], y), hi[0] = std::max(hi[0], x), hi[1] = std::max(hi[1], y);
    };
    for (const auto& t : c.tanks) take(t.lo[0], t.lo[1]), take(t.hi[0], t.hi[1]);
    for (const auto& w : c.walls)
      for (const auto& q : w.points) take(q[0], q[1]);
    const double d = s.grains.diameter;
    const double sites = lo[0] <= hi[0] ? ((hi[0] - lo[0]) / d + 8) * ((hi[1] - lo[1]) / d + 8) : 0.0;
    if (!(sites <= kMaxDryGrainSites))
      g.fail("diameter", "the geometry spans about " + std::to_string(static_cast<long long>(std::min(sites, 9e18))) +
                             " grain sites at this diameter, more than " +
                             std::to_string(static_cast<long long>(kMaxDryGrainSites)) + ": expected a larger diameter");
  }

  // Walls: tank floors and sides, and polylines, as DEM segments.
  auto add_segment = [&](const V2& a, const V2& b) { s.walls.push_back(sediment::Wall<2>::segment(a, b)); };
  for (const auto& t : c.tanks) {
    const V2 lo = v2(t.lo), hi = v2(t.hi);
    add_segment(V2(lo[0], lo[1]), V2(hi[0], lo[1]));
    add_segment(V2(lo[0], lo[1]), V2(lo[0], hi[1]));
    add_segment(V2(hi[0], lo[1]), V2(hi[0], hi[1]));
    if (rough)
      for (double x = lo[0] + 0.5 * s.grains.diameter; x < hi[0]; x += s.grains.diameter) {
        s.fixed_positions.push_back(V2(x, lo[1]));
        s.fixed_diameters.push_back(s.grains.diameter);
      }
  }
  for (std::size_t w = 0; w < c.walls.size(); ++w) {
    const auto& pts = c.walls[w].points;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (c.walls[w].remove_at >= 0) {
        if (s.gate) throw CaseError(origin + ":" + std::to_string(c.walls[w].line) + ": wall[" + std::to_string(w) +
                                    "].remove_at: only one removable wall (gate) of one segment is supported");
        if (pts.size() != 2)
          throw CaseError(origin + ":" + std::to_string(c.walls[w].line) + ": wall[" + std::to_string(w) +
                          "].remove_at: a removable wall must be a single segment");
        s.gate = s.walls.size();
      }
      add_segment(v2(pts[i - 1]), v2(pts[i]));
    }
  }
  if (s.walls.empty()) root.fail("tank", "a dry granular case needs a [[tank]] or a [[wall]] to hold the grains");

  const double floor_lift = rough ? 0.5 * s.grains.diameter : 0.0;
  for (auto& b : root.list("grain_box")) {
    sediment::LatticeBox<2> box;
    box.lower = v2(b.vector("min", 2));
    box.upper = v2(b.vector("max", 2));
    box.lower[1] += floor_lift;
    box.gap = b.number("gap");
    box.jitter = b.number("jitter");
    if (!(box.upper[0] > box.lower[0] && box.upper[1] > box.lower[1])) b.fail("max", "expected max > min (empty box)");
    s.boxes.push_back(box);
  }
  if (root.has("pour")) {
    Scope p = root.section("pour");
    sediment::PourSource<2> src;
    src.centre = v2(p.vector("centre", 2));
    src.width = p.number("width");
    src.rate = p.number("rate");
    src.count = static_cast<std::size_t>(p.integer("count"));
    src.speed = p.number("speed");
    src.above_heap = p.number("above_heap");
    s.pour = src;
  }
  if (s.boxes.empty() && !s.pour) root.fail("grain_box", "a dry granular case needs [[grain_box]] or [pour]");

  for (auto& p : root.list("grain_probe")) {
    GrainProbe gp;
    gp.name = p.string("name");
    gp.type = p.choice("type", kGrainProbeTypeNames);
    gp.origin = p.number("origin");
    gp.max_gap = p.number_or("max_gap", 2.0 * s.grains.diameter);
    d.probes.push_back(gp);
  }

  d.settle = root.section("time").number("settle");
  s.end_time = d.settle + c.time_end;
  if (s.gate) {
    for (const auto& w : c.walls)
      if (w.remove_at >= 0) s.gate_time = d.settle + w.remove_at;
  }
  s.gravity = V2(c.fluid.gravity[0], c.fluid.gravity[1]);
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw CaseError(origin + ": " + e.what());
  }
  return d;
}

}  // namespace scour::scene
