// The sand surface z_sand (bed.hpp, sand_surface): the upper boundary of the bed and of the
// sediment resting on it, read as a round-footed gauge would, on constructed particle sets.
#include "scour/coupling/bed.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

using namespace scour;
using coupling::MovableBed;
using coupling::SandSurfaceParams;
using coupling::Vec2;
using fluid::Kind;

namespace {

constexpr double l0 = 0.01;

// A level bed `cols` wide and `layers` deep (top face at y = 0), all movable.
struct Bed {
  fluid::Particles<2> p;
  explicit Bed(int cols, int layers = 4) {
    for (int i = 0; i < cols; ++i)
      for (int j = 0; j < layers; ++j)
        p.add(Vec2((i + 0.5) * l0, -(j + 0.5) * l0), Vec2::Zero(), j == 0 ? Kind::WallSurface : Kind::Dummy,
              fluid::flag::movable_bed);
  }
  std::size_t add(const Vec2& x, Kind k, const Vec2& v = Vec2::Zero()) {
    p.add(x, v, k, 0);
    return p.size() - 1;
  }
  // Takes the particle at column i, row j (0 = top) out of the bed, as a pick does.
  void pick(int i, int j) {
    for (std::size_t k = 0; k < p.size(); ++k)
      if (std::abs(p.position[k][0] - (i + 0.5) * l0) < 1e-9 && std::abs(p.position[k][1] + (j + 0.5) * l0) < 1e-9) {
        p.kind[k] = Kind::Water;  // gone from the bed and not sediment: not sand
        p.flags[k] = 0;
      }
  }
  std::vector<double> surface(const SandSurfaceParams& s = {}) const {
    const MovableBed bed(p, l0, 2.1 * l0);
    std::vector<double> z;
    coupling::sand_surface(bed, p, s, z);
    return z;
  }
  std::vector<double> top() const {
    const MovableBed bed(p, l0, 2.1 * l0);
    std::vector<double> z;
    coupling::bed_profile(bed, p, z);
    return z;
  }
};

}  // namespace

TEST(coupling_sand_surface, an_intact_level_bed_reads_its_top_face_for_any_gauge) {
  const Bed b(12);
  for (double R : {0.0, 0.5, 1.0, 2.0}) {
    SandSurfaceParams s;
    s.gauge_radius = R;
    const auto z = b.surface(s);
    const auto zb = b.top();
    ASSERT_EQ(z.size(), 12u);
    for (std::size_t c = 0; c < z.size(); ++c) {
      EXPECT_NEAR(z[c], 0.0, 1e-12) << "R = " << R << ", column " << c;
      EXPECT_NEAR(z[c], zb[c], 1e-12);
    }
  }
}

TEST(coupling_sand_surface, a_pit_narrower_than_the_foot_reads_shallower_than_its_bottom) {
  // One top particle gone: the column's own top is one spacing lower. A gauge ball of radius
  // R = l0 rests on the two neighbours at x +- l0: its centre sqrt((1.5 l0)^2 - l0^2) above
  // their centres, so it reads 1.118 l0 - l0 above their centres, 0.382 l0 below the face.
  Bed b(12);
  b.pick(6, 0);
  const auto z = b.surface();
  EXPECT_NEAR(z[6], -0.5 * l0 + (std::sqrt(1.25) - 1.0) * l0, 1e-12);
  EXPECT_NEAR(b.top()[6], -l0, 1e-12) << "the never-picked bed reads the whole layer";
  // The disc envelope (R = 0) reaches the bottom of a one-particle pit.
  SandSurfaceParams s;
  s.gauge_radius = 0;
  EXPECT_NEAR(b.surface(s)[6], -l0, 1e-12);
  // A pit three columns wide is wider than the foot: its middle reads the full layer.
  b.pick(5, 0);
  b.pick(7, 0);
  EXPECT_NEAR(b.surface()[6], -l0, 1e-12);
}

TEST(coupling_sand_surface, resting_sediment_refills_the_surface_and_moving_sediment_does_not) {
  Bed b(12);
  for (int i = 4; i <= 8; ++i) b.pick(i, 0);  // a hole one layer deep, five wide
  EXPECT_NEAR(b.surface()[6], -l0, 1e-12);
  // A grain at rest in the hole, off the lattice: the surface at its column is its top.
  const auto k = b.add(Vec2(6.5 * l0 + 0.2 * l0, -0.5 * l0 + 0.01 * l0), Kind::Sediment);
  const double top = b.p.position[k][1] + std::sqrt(1.5 * 1.5 - 0.2 * 0.2) * l0 - l0;
  EXPECT_NEAR(b.surface()[6], top, 1e-12);
  EXPECT_GT(b.surface()[6], -l0 + 0.4 * l0) << "sub-spacing: the grain's top, not a whole layer";
  // The same grain moving faster than rest_speed is in motion, not sand.
  b.p.velocity[k] = Vec2(0.0, -0.2);
  EXPECT_NEAR(b.surface()[6], -l0, 1e-12);
  // Slow again, but suspended 5 spacings above the bed: not sand either.
  b.p.velocity[k] = Vec2::Zero();
  b.p.position[k] = Vec2(6.5 * l0, 5 * l0);
  EXPECT_NEAR(b.surface()[6], -l0, 1e-12);
}

TEST(coupling_sand_surface, sediment_resting_on_resting_sediment_is_sand) {
  Bed b(12);
  // A column of three resting grains on the bed at x = 6.5 l0: the surface is the top one's.
  for (int j = 0; j < 3; ++j) b.add(Vec2(6.5 * l0, (j + 0.5) * l0), Kind::Sediment);
  EXPECT_NEAR(b.surface()[6], 3 * l0, 1e-12);
  // Break the chain: the middle grain moves off; the top grain now floats, the lowest stays.
  b.p.velocity[b.p.size() - 2] = Vec2(0.5, 0.0);
  EXPECT_NEAR(b.surface()[6], l0, 1e-12);
}

TEST(coupling_sand_surface, the_volume_under_the_surface_of_an_intact_bed_is_its_particle_area) {
  Bed b(12, 5);
  const MovableBed bed(b.p, l0, 2.1 * l0);
  std::vector<double> z;
  coupling::sand_surface(bed, b.p, {}, z);
  EXPECT_NEAR(coupling::surface_volume(bed, z, -1, 1), coupling::bed_volume(bed, b.p, -1, 1), 1e-15);
  EXPECT_NEAR(coupling::surface_volume(bed, z, -1, 1), 60 * l0 * l0, 1e-15);
  EXPECT_NEAR(coupling::surface_volume(bed, z, 0.0, 3.1 * l0), 15 * l0 * l0, 1e-15) << "three columns";
}

TEST(coupling_sand_surface, bad_keys_are_refused_by_name) {
  SandSurfaceParams s;
  s.rest_speed = -1;
  try {
    s.validate();
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bed_profile.rest_speed"), std::string::npos) << e.what();
  }
  s = {};
  s.gauge_radius = 6;
  EXPECT_THROW(s.validate(), std::invalid_argument);
}

// ---- the slope check's geometry (slump.hpp) ----------------------------------------------

#include "scour/coupling/slump.hpp"

namespace {
std::vector<double> columns(int n) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back((i + 0.5) * l0);
  return x;
}
}  // namespace

TEST(coupling_slump, excess_is_the_height_above_the_lowest_repose_cone) {
  const auto x = columns(11);
  const double t = std::tan(32.0 * std::numbers::pi / 180.0);
  // A straight slope of angle a: every inner column stands (tan a - tan phi) dx above the cone
  // of its neighbour one column downhill, and further columns give lower cones when a > phi.
  for (double a : {20.0, 45.0, 60.0}) {
    std::vector<double> z;
    for (double xi : x) z.push_back(-xi * std::tan(a * std::numbers::pi / 180.0));
    int side = 0;
    const double e = coupling::slump_excess(x, z, 5, t, 5 * l0, &side);
    const double ta = std::tan(a * std::numbers::pi / 180.0);
    const double expected = a > 32 ? 5 * l0 * (ta - t) : l0 * (ta - t);
    EXPECT_NEAR(e, expected, 1e-12) << a << " deg";
    EXPECT_EQ(side, 1) << "downhill is +x";
  }
  // Level: every cone is one spacing tan phi above the column.
  const std::vector<double> level(11, 0.0);
  EXPECT_NEAR(coupling::slump_excess(x, level, 0, t, 5 * l0), -l0 * t, 1e-12);
  // Nothing within reach: no cone.
  EXPECT_EQ(coupling::slump_excess(x, level, 5, t, 0.5 * l0), -std::numeric_limits<double>::infinity());
}

TEST(coupling_slump, a_gentle_lattice_staircase_stands_and_a_cliff_does_not) {
  // A 1:4 staircase of whole layers, read by the slope check's gauge (one spacing): no column
  // exceeds the slack, at repose 32 deg; the same bed with a 3-layer cliff exceeds it.
  const double t = std::tan(32.0 * std::numbers::pi / 180.0);
  const double slack = coupling::slump_slack(l0, t);
  // The gauge splits a one-layer step into rises of sqrt(1.25) - 0.5 = 0.618 and 0.382
  // spacings; at 32 deg that is within l0 tan(phi) = 0.625 l0, so only the margin remains.
  EXPECT_NEAR(slack, l0 * (std::max(std::sqrt(1.25) - 0.5 - t, 0.0) + 0.05), 1e-15);
  EXPECT_NEAR(coupling::slump_slack(l0, std::tan(20.0 * std::numbers::pi / 180.0)),
              l0 * (std::sqrt(1.25) - 0.5 - std::tan(20.0 * std::numbers::pi / 180.0) + 0.05), 1e-15);
  Bed b(24, 8);
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < i / 4; ++j) b.pick(i, j);  // column i lowered by floor(i/4) layers
  coupling::SandSurfaceParams gauge;
  gauge.gauge_radius = coupling::kSlumpGauge;
  const auto z = b.surface(gauge);
  const auto x = columns(24);
  for (std::size_t c = 0; c < x.size(); ++c)
    EXPECT_LE(coupling::slump_excess(x, z, c, t, coupling::kSlumpWindow * l0), slack) << "column " << c;
  Bed cliff(24, 8);
  for (int i = 12; i < 24; ++i)
    for (int j = 0; j < 3; ++j) cliff.pick(i, j);
  const auto zc = cliff.surface(gauge);
  // The cliff's crest stands 3 layers above the column two along, whose cone rises 2 l0 tan(phi).
  EXPECT_NEAR(coupling::slump_excess(x, zc, 11, t, coupling::kSlumpWindow * l0), 3 * l0 - 2 * l0 * t, 1e-12);
}
