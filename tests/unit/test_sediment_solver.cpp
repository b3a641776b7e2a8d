// DEM stepper: statics, contact history across neighbour rebuilds, determinism over
// thread counts, sleeping grains, external loads and sub-stepping, 3D.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "scour/sediment/cell_grid.hpp"
#include "scour/sediment/dem_solver.hpp"
#include "scour/sediment/probes.hpp"

using namespace scour::sediment;

namespace {

constexpr double kD = 0.01;
constexpr double kRho = 2650.0;
const Vec<2> kG2(0.0, -9.81);

ContactParams sand(double k = 2.0e4) {
  ContactParams p;
  p.stiffness = k;
  p.restitution = 0.5;
  p.friction = 0.5;
  p.rolling_friction = 0.2;
  return p;
}

SleepParams no_sleep() {
  SleepParams s;
  s.enabled = false;
  return s;
}

// A hexagonal block of `rows` rows of `cols` grains in a box [0, cols d] x [0, ∞).
Grains<2> hex_block(int cols, int rows, double gap = 1e-4) {
  Grains<2> g;
  const double a = kD + gap;
  for (int r = 0; r < rows; ++r) {
    const int n = r % 2 == 0 ? cols : cols - 1;
    for (int c = 0; c < n; ++c) {
      const double x = (c + 0.5 + 0.5 * (r % 2)) * a;
      const double y = 0.5 * kD + gap + r * a * std::sqrt(3.0) / 2.0;
      g.add(Vec<2>(x, y), kD, kRho);
    }
  }
  return g;
}

void add_box(DemSolver<2>& s, double width) {
  s.add_wall(Wall<2>::plane(Vec<2>::Zero(), Vec<2>::UnitY()));
  s.add_wall(Wall<2>::plane(Vec<2>::Zero(), Vec<2>::UnitX()));
  s.add_wall(Wall<2>::plane(Vec<2>(width, 0.0), -Vec<2>::UnitX()));
}

// A mobile grain (id 30) resting in the groove between two fixed grains (ids 10, 20).
Grains<2> groove() {
  Grains<2> g;
  g.add(Vec<2>(-0.55 * kD, 0.5 * kD), kD, kRho, true, 10);
  g.add(Vec<2>(0.55 * kD, 0.5 * kD), kD, kRho, true, 20);
  const double h = std::sqrt(kD * kD - 0.55 * 0.55 * kD * kD);
  g.add(Vec<2>(0.0, 0.5 * kD + h - 1e-6), kD, kRho, false, 30);
  return g;
}

void run(DemSolver<2>& s, double t, const ExternalLoad<2>& load = {}) {
  const double end = s.time() + t;
  while (s.time() < end) s.step(kG2, load);
}

}  // namespace

TEST(sediment_solver, RestingStackIsStatic) {
  // A hex block of 3 rows in a box settles and then stays put: no creep beyond 1e-4 d
  // over 3 s, kinetic energy ~ 0.
  const int cols = 6;
  DemSolver<2> s(hex_block(cols, 3), sand(), no_sleep());
  add_box(s, cols * (kD + 1e-4));
  run(s, 0.5);
  const auto x0 = s.grains().position;
  run(s, 3.0);
  double creep = 0.0;
  for (std::size_t i = 0; i < x0.size(); ++i) {
    creep = std::max(creep, (s.grains().position[i] - x0[i]).norm());
  }
  EXPECT_LT(creep, 1e-4 * kD);
  const double m = s.grains().mass[0];
  EXPECT_LT(s.kinetic_energy(), 1e-12 * m * 9.81 * kD * s.grains().size());
  // the weight is carried: every grain is above the floor, overlaps are small
  for (const auto& x : s.grains().position) EXPECT_GT(x.y(), 0.45 * kD);
}

TEST(sediment_solver, GrainOnInclineHeldByTangentialSpring) {
  // μ = 0.5 > tan 15°: a grain placed on a 15° incline sticks (static friction from the
  // tangential spring), the spring stretch balances m g sin θ.
  const double theta = 15.0 * std::numbers::pi / 180.0;
  const Vec<2> n(-std::sin(theta), std::cos(theta));
  Grains<2> g;
  g.add(n * (0.5 * kD), kD, kRho);
  ContactParams p = sand();
  p.rolling_friction = 0.5;  // keeps it from rolling down
  DemSolver<2> s(g, p, no_sleep());
  s.add_wall(Wall<2>::plane(Vec<2>::Zero(), n));
  run(s, 0.3);
  const Vec<2> x0 = s.grains().position[0];
  run(s, 1.0);
  EXPECT_LT((s.grains().position[0] - x0).norm(), 1e-5 * kD);
}

TEST(sediment_solver, PairsOfUnequalGrainsKeepTheirOwnConstants) {
  // Three head-on collisions at once in one solver, far apart, no gravity: two equal grains,
  // a grain against one of twice its diameter, and a grain against a fixed grain. Each pair
  // has its own reduced mass, radius and rolling inertia, and pairs share a stored set of
  // constants only where these are equal; the linear law's damping is derived from the
  // restitution for each pair's own reduced mass, so each rebounds with e and the free pairs
  // keep their momentum. Within 3 %: at the default step the time integration gives 0.4992,
  // 0.5065 and 0.4967 for e = 0.5 (0.4999, 0.5007, 0.5001 at a tenth of the step), while the
  // constants of the equal pair given to the unequal one would give it about 0.60.
  ContactParams p = sand();
  p.friction = 0.0;  // head-on: no tangential load anyway
  const double e = p.restitution, v0 = 0.1, gap = 1e-3;
  Grains<2> g;
  g.add(Vec<2>(0.0, 0.0), kD, kRho);                           // 0 - 1: equal
  g.add(Vec<2>(kD + gap, 0.0), kD, kRho);
  g.add(Vec<2>(0.0, 0.2), kD, kRho);                           // 2 - 3: d against 2d
  g.add(Vec<2>(1.5 * kD + gap, 0.2), 2.0 * kD, kRho);
  g.add(Vec<2>(0.0, 0.4), kD, kRho);                           // 4 - 5: against a fixed grain
  g.add(Vec<2>(kD + gap, 0.4), kD, kRho, true);
  g.velocity[0] = Vec<2>(v0, 0.0), g.velocity[1] = Vec<2>(-v0, 0.0);
  g.velocity[2] = Vec<2>(v0, 0.0), g.velocity[3] = Vec<2>(-v0, 0.0);
  g.velocity[4] = Vec<2>(v0, 0.0);
  DemSolver<2> s(g, p, no_sleep());
  const auto& G = s.grains();
  const double m2 = G.mass[2], m3 = G.mass[3];
  const double p23 = m2 * v0 - m3 * v0;
  const double end = 0.1;
  while (s.time() < end) s.step(Vec<2>::Zero(), {});
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE("pair " + std::to_string(k));
    const std::size_t a = 2 * k, b = 2 * k + 1;
    const double before = 2.0 * v0 - (k == 2 ? v0 : 0.0);  // closing speed
    const double after = G.velocity[b].x() - G.velocity[a].x();  // opening speed
    EXPECT_NEAR(after / before, e, 0.03 * e);
  }
  EXPECT_NEAR(m2 * G.velocity[2].x() + m3 * G.velocity[3].x(), p23, 1e-12 * m2 * v0);
  EXPECT_EQ(G.velocity[5].norm(), 0.0);
}

TEST(sediment_solver, ContactHistorySurvivesRebuild) {
  // A grain resting in the groove between two fixed grains, pushed sideways by a
  // constant external force below the Coulomb limit: the tangential springs carry it.
  // Forcing a neighbour-list rebuild before every step must change nothing.
  auto make = [] {
    Grains<2> g = groove();
    DemSolver<2> s(g, sand(), no_sleep());
    s.add_wall(Wall<2>::plane(Vec<2>::Zero(), Vec<2>::UnitY()));
    return s;
  };
  DemSolver<2> a = make(), b = make();
  const double m = a.grains().mass[2];
  std::vector<Vec<2>> push(3, Vec<2>::Zero());
  push[2] = Vec<2>(0.1 * m * 9.81, 0.0);
  const ExternalLoad<2> load{push, {}};
  for (int n = 0; n < 20000; ++n) {
    a.step(kG2, load);
    b.force_rebuild();
    b.step(kG2, load);
  }
  EXPECT_GT(b.rebuild_count(), 10000u);
  EXPECT_LT(a.rebuild_count(), 5u);
  const auto ha = a.history(30, 10), hb = b.history(30, 10);
  ASSERT_TRUE(ha && hb);
  EXPECT_GT(ha->slip.norm(), 0.0);
  EXPECT_EQ(ha->slip, hb->slip);
  EXPECT_EQ(a.grains().position[2], b.grains().position[2]);
  // history seen from the other grain is the opposite stretch
  EXPECT_EQ(a.history(10, 30)->slip, -ha->slip);
  // and the grain is held: it has not slid off the groove
  EXPECT_LT(std::abs(a.grains().position[2].x()), 0.05 * kD);
}

// The grain held in the groove by its tangential springs (above), with two far fixed grains
// that never touch it: removing those two one after the other (no step between, as the
// coupling does when grains leave the domain and proxies are dropped), or restoring the
// solver from a checkpoint into a fresh one, must keep the springs: the run goes on bit for
// bit as the undisturbed one after the restore, and as near as rounding after the removals.
TEST(sediment_solver, HistoryKeptAcrossTwoRemovalsAndARestore) {
  auto make = [] {
    Grains<2> g = groove();
    g.add(Vec<2>(1.0, 0.5 * kD), kD, kRho, true, 40);
    g.add(Vec<2>(1.1, 0.5 * kD), kD, kRho, true, 50);
    DemSolver<2> s(g, sand(), no_sleep());
    s.add_wall(Wall<2>::plane(Vec<2>::Zero(), Vec<2>::UnitY()));
    return s;
  };
  DemSolver<2> a = make(), b = make(), c = make();
  const double m = a.grains().mass[2];
  std::vector<Vec<2>> push(5, Vec<2>::Zero());
  push[2] = Vec<2>(0.1 * m * 9.81, 0.0);
  const ExternalLoad<2> load{push, {}};
  const ExternalLoad<2> load3{std::span<const Vec<2>>(push).first(3), {}};
  for (int n = 0; n < 5000; ++n) a.step(kG2, load), b.step(kG2, load), c.step(kG2, load);
  const std::vector<std::uint8_t> drop40{1, 1, 1, 0, 1}, drop50{1, 1, 1, 0};
  b.remove_grains(drop40);
  b.remove_grains(drop50);
  DemSolver<2> d = make();
  d.restore(c.checkpoint());
  for (int n = 0; n < 5000; ++n) a.step(kG2, load), b.step(kG2, load3), d.step(kG2, load);
  const auto ha = a.history(30, 10), hb = b.history(30, 10), hd = d.history(30, 10);
  ASSERT_TRUE(ha && hb && hd);
  EXPECT_GT(ha->slip.norm(), 0.0);
  // a removal re-evaluates the forces at the start of the next step (rounding-level change);
  // a lost spring would have to stretch again by the whole slip, moving the grain as far
  EXPECT_LT((hb->slip - ha->slip).norm(), 1e-3 * ha->slip.norm());
  EXPECT_LT((b.grains().position[2] - a.grains().position[2]).norm(), 1e-3 * ha->slip.norm());
  EXPECT_EQ(hd->slip, ha->slip);
  EXPECT_EQ(hd->roll, ha->roll);
  EXPECT_EQ(d.grains().position[2], a.grains().position[2]);
  EXPECT_EQ(d.grains().velocity[2], a.grains().velocity[2]);
  EXPECT_EQ(d.grains().omega[2], a.grains().omega[2]);
}

TEST(sediment_solver, DeterministicForAnyThreadCount) {
  auto run_with = [](int threads) {
    omp_set_num_threads(threads);
    DemSolver<2> s(hex_block(120, 50, 2e-3), sand(), no_sleep());
    add_box(s, 120 * (kD + 2e-3));
    for (int n = 0; n < 600; ++n) s.step(kG2);
    return s.grains().position;
  };
  const int saved = omp_get_max_threads();
  const auto one = run_with(1);
  const auto two = run_with(2);
  omp_set_num_threads(saved);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << "grain " << i;
}

TEST(sediment_solver, SettledPileSleepsAndCostsNothing) {
  const int cols = 10;
  DemSolver<2> s(hex_block(cols, 6), sand());
  add_box(s, cols * (kD + 1e-4));
  const std::size_t n = s.grains().size();
  std::uint64_t e0 = s.pair_evaluations();
  run(s, 0.05);
  const double early = double(s.pair_evaluations() - e0) / double(s.steps());
  EXPECT_EQ(s.awake_count(), n);
  run(s, 1.5);
  EXPECT_EQ(s.awake_count(), 0u);
  const std::uint64_t e1 = s.pair_evaluations(), st1 = s.steps();
  const auto x1 = s.grains().position;
  run(s, 0.5);
  const double late = double(s.pair_evaluations() - e1) / double(s.steps() - st1);
  EXPECT_GT(early, 2.0 * n);  // every contact evaluated while moving
  EXPECT_EQ(late, 0.0);       // nothing evaluated once asleep
  EXPECT_EQ(s.grains().position, x1);
}

TEST(sediment_solver, SleepingGrainsAreWokenWhenHit) {
  const int cols = 10;
  DemSolver<2> s(hex_block(cols, 4), sand());
  add_box(s, cols * (kD + 1e-4));
  run(s, 1.5);
  ASSERT_EQ(s.awake_count(), 0u);
  double top = 0.0;
  for (const auto& x : s.grains().position) top = std::max(top, x.y());
  // drop a grain from 5 d above the top row, right above a top-row grain
  std::size_t below = 0;
  for (std::size_t i = 0; i < s.grains().size(); ++i) {
    if (s.grains().position[i].y() > top - 0.1 * kD) below = i;
  }
  Vec<2> x = s.grains().position[below];
  x.y() += 5.0 * kD;
  const std::size_t hit = s.grains().add(x, kD, kRho);
  s.grains_changed();
  std::size_t max_awake = 0;
  bool below_woke = false;
  const Vec<2> below_x0 = s.grains().position[below];
  for (int n = 0; n < 40000 && !(s.awake_count() == 0 && n > 100); ++n) {
    s.step(kG2);
    max_awake = std::max(max_awake, s.awake_count());
    below_woke = below_woke || !s.grains().sleeping[below];
  }
  EXPECT_TRUE(below_woke);
  EXPECT_GT(max_awake, 2u);  // the struck grain and its neighbours
  // the dropped grain rests on the pile instead of sinking through sleepers
  EXPECT_GT(s.grains().position[hit].y(), top + 0.5 * kD);
  EXPECT_GT((s.grains().position[below] - below_x0).norm(), 0.0);
  EXPECT_EQ(s.awake_count(), 0u);  // and everything went back to sleep
}

TEST(sediment_solver, ExternalForceWakesSleeper) {
  const int cols = 8;
  DemSolver<2> s(hex_block(cols, 2), sand());
  add_box(s, cols * (kD + 1e-4));
  run(s, 1.5);
  ASSERT_EQ(s.awake_count(), 0u);
  const std::size_t n = s.grains().size();
  std::size_t top = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.grains().position[i].y() > s.grains().position[top].y()) top = i;
  }
  std::vector<Vec<2>> f(n, Vec<2>::Zero());
  f[top] = Vec<2>(0.0, 3.0 * s.grains().mass[top] * 9.81);  // lift: 3 m g up
  const double y0 = s.grains().position[top].y();
  for (int k = 0; k < 10; ++k) s.advance(1e-3, kG2, {f, {}});
  EXPECT_FALSE(s.grains().sleeping[top]);
  // net 2 g upward for 10 ms: rises by ~ g t² = 1 mm (contact push-off adds a little)
  EXPECT_GT(s.grains().position[top].y() - y0, 0.5 * 9.81 * 0.01 * 0.01);
}

TEST(sediment_solver, AdvanceSubstepsWithConstantLoad) {
  // velocity Verlet is exact for a constant force: x = ½ (F/m) t²
  Grains<2> g;
  g.add(Vec<2>::Zero(), kD, kRho);
  DemSolver<2> s(g, sand(), no_sleep());
  const double m = s.grains().mass[0];
  std::vector<Vec<2>> f{Vec<2>(2.0 * m, -1.0 * m)};
  std::vector<Spin<2>> t{Spin<2>::Constant(0.5 * s.grains().inertia[0])};
  const double total = 7.3e-3;
  const int n = s.advance(total, Vec<2>::Zero(), {f, t});
  EXPECT_EQ(n, static_cast<int>(std::ceil(total / s.stable_dt())));
  EXPECT_NEAR(s.time(), total, 1e-15);
  EXPECT_NEAR(s.grains().position[0].x(), 0.5 * 2.0 * total * total, 1e-12);
  EXPECT_NEAR(s.grains().position[0].y(), -0.5 * 1.0 * total * total, 1e-12);
  EXPECT_NEAR(s.grains().omega[0](0), 0.5 * total, 1e-12);
  // gravity as a parameter: same result with g instead of the external force
  DemSolver<2> s2(g, sand(), no_sleep());
  s2.advance(total, Vec<2>(2.0, -1.0));
  EXPECT_NEAR((s2.grains().position[0] - s.grains().position[0]).norm(), 0.0, 1e-15);
}

TEST(sediment_solver, StableDtIsFractionOfContactDuration) {
  Grains<2> g;
  g.add(Vec<2>::Zero(), kD, kRho);
  g.add(Vec<2>(1.0, 0.0), 0.5 * kD, kRho);
  ContactParams p = sand();
  p.dt_fraction = 40.0;
  DemSolver<2> s(g, p);
  const double m_small = sphere_mass(0.5 * kD, kRho);
  EXPECT_DOUBLE_EQ(s.contact_duration(),
                   linear_contact_duration(p.stiffness, 0.5 * m_small, p.restitution));
  EXPECT_DOUBLE_EQ(s.stable_dt(), s.contact_duration() / 40.0);
  EXPECT_DOUBLE_EQ(s.dt(), s.stable_dt());
}

TEST(sediment_solver, ThreeDimensionalBoxSettles) {
  Grains<3> g;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 3; ++k)
        g.add(Vec<3>((i + 0.5) * 1.05 * kD, (j + 0.5) * 1.05 * kD, (k + 0.6) * 1.05 * kD), kD,
              kRho);
  DemSolver<3> s(g, sand(), no_sleep());
  s.add_wall(Wall<3>::plane(Vec<3>::Zero(), Vec<3>::UnitZ()));
  for (int a = 0; a < 2; ++a) {
    s.add_wall(Wall<3>::plane(Vec<3>::Zero(), Vec<3>::Unit(a)));
    s.add_wall(Wall<3>::plane(Vec<3>::Unit(a) * 4.2 * kD, -Vec<3>::Unit(a)));
  }
  const Vec<3> grav(0.0, 0.0, -9.81);
  const double t_end = 1.5;
  while (s.time() < t_end) s.step(grav);
  double vmax = 0.0;
  for (std::size_t i = 0; i < s.grains().size(); ++i) {
    vmax = std::max(vmax, s.grains().velocity[i].norm());
    EXPECT_GT(s.grains().position[i].z(), 0.45 * kD);
    EXPECT_LT(s.grains().position[i].x(), 4.2 * kD);
  }
  EXPECT_LT(vmax, 1e-3);
  // the floor carries the whole weight
  double fz = 0.0, w = 0.0;
  for (std::size_t i = 0; i < s.grains().size(); ++i) {
    fz += s.force()[i].z();
    w += s.grains().mass[i] * 9.81;
  }
  EXPECT_LT(std::abs(fz), 1e-3 * w);  // net force ~ 0: weight balanced
}

TEST(sediment_solver, CellGridFindsExactlyTheClosePairs) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec<3>> x(800);
  for (auto& p : x) p = Vec<3>(u(rng), 0.5 * u(rng), 2.0 * u(rng));
  const double cut = 0.08;
  CellGrid<3> grid;
  grid.build(x, cut);
  std::set<std::pair<std::size_t, std::size_t>> found, brute;
  grid.for_each_pair(std::span<const Vec<3>>(x), cut, [&](std::size_t i, std::size_t j) {
    EXPECT_TRUE(found.insert({std::min(i, j), std::max(i, j)}).second) << "pair twice";
  });
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      if ((x[i] - x[j]).norm() < cut) brute.insert({i, j});
  EXPECT_EQ(found, brute);
}

TEST(sediment_probes, ReposeFitOfASyntheticHeap) {
  // grains stacked in columns whose tops follow a 32° triangle
  Grains<2> g;
  const double slope = std::tan(32.0 * std::numbers::pi / 180.0);
  for (int c = -30; c <= 30; ++c) {
    const double x = c * kD;
    const double top = slope * (30 * kD - std::abs(x));
    for (double y = 0.5 * kD; y + 0.5 * kD <= top + 1e-12; y += kD) g.add(Vec<2>(x, y), kD, kRho);
  }
  const ReposeFit f = repose_fit(g);
  EXPECT_NEAR(f.left_deg, 32.0, 1.5);
  EXPECT_NEAR(f.right_deg, 32.0, 1.5);
  EXPECT_GE(f.left_points, 10);
  EXPECT_NEAR(max_height(g), slope * 30 * kD, kD);
}

TEST(sediment_probes, FrontAndHeight) {
  Grains<2> g;
  for (int i = 0; i < 10; ++i) g.add(Vec<2>((i + 0.5) * kD, 0.5 * kD), kD, kRho);
  g.add(Vec<2>(0.5, 0.5 * kD), kD, kRho);                // an isolated grain far out
  g.add(Vec<2>(2.0, 3.0), kD, kRho, true);               // fixed grains never count
  EXPECT_NEAR(front_x(g, 0.0), 0.5 + 0.5 * kD, 1e-12);
  EXPECT_NEAR(front_x(g, 0.0, 2.0 * kD), 10 * kD, 1e-12);  // connected deposit only
  EXPECT_NEAR(max_height(g), kD, 1e-12);
  EXPECT_NEAR(height_at(g, 0.0, kD), kD, 1e-12);
}
