// [[bed]] in the case file: the movable sand bed lattice, its keys and its errors.
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace scour::scene;
using scour::fluid::Kind;
namespace flag = scour::fluid::flag;

namespace {

const char* kTank = R"(
[time]
end = 0.5
[particles]
spacing = 0.01
[[tank]]
min = [0.0, 0.0]
max = [0.4, 0.3]
)";

std::string with(const std::string& extra) { return std::string(kTank) + extra; }

// The 1/20 slope from 0.06 m to 0.04 m over the tank, with `bottom` (thickness or base).
Case slope_case(const std::string& bottom) {
  return load_case_text(with("[[bed]]\nsurface = [[0.0, 0.06], [0.4, 0.04]]\n" + bottom +
                             "\n[[water]]\nmin = [0.0, 0.07]\nmax = [0.4, 0.15]\n"),
                        "slope.toml");
}

void expect_error(const std::string& text, std::initializer_list<std::string> fragments) {
  try {
    const Case c = load_case_text(text, "bad.toml");
    build_particles<2>(c);
    FAIL() << "accepted a bad case; expected an error with '" << *fragments.begin() << "'";
  } catch (const CaseError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    for (const auto& f : fragments) EXPECT_NE(m.find(f), std::string::npos) << "'" << f << "' not in: " << m;
  }
}

}  // namespace

TEST(scene_bed, box_bed_is_a_movable_lattice_with_a_surface_layer) {
  const Case c = load_case_text(with(R"(
[[bed]]
min = [0.0, 0.0]
max = [0.4, 0.05]
[[water]]
min = [0.0, 0.05]
max = [0.4, 0.15]
)"), "bed.toml");
  ASSERT_EQ(c.beds.size(), 1u);
  const auto p = build_particles<2>(c);
  int surface = 0, dummy = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.flags[i] & flag::movable_bed)) {
      EXPECT_TRUE(p.kind[i] == Kind::Water || p.position[i][1] < 0 || p.position[i][0] < 0 || p.position[i][0] > 0.4)
          << "a fixed wall particle inside the bed region";
      continue;
    }
    const double y = p.position[i][1];
    EXPECT_GT(y, 0.0);
    EXPECT_LT(y, 0.05);
    if (p.kind[i] == Kind::WallSurface) {
      ++surface;
      EXPECT_NEAR(y, 0.045, 1e-12) << "surface layer half a spacing below the face";
    } else {
      ASSERT_EQ(p.kind[i], Kind::Dummy);
      ++dummy;
    }
  }
  EXPECT_EQ(surface, 40);
  EXPECT_EQ(dummy, 160);
  EXPECT_EQ(c.fluid.sediment_density, 2650.0);
  EXPECT_EQ(c.sediment_mode, scour::coupling::SedimentMode::Pickup);
  // Cases with a bed get the contract's probes.
  std::map<std::string, scour::coupling::ProbeType> probes;
  for (const auto& q : c.probes) probes[q.name] = q.type;
  EXPECT_EQ(probes.at("scour_depth_max"), scour::coupling::ProbeType::ScourDepth);
  EXPECT_EQ(probes.at("bed_volume"), scour::coupling::ProbeType::BedVolume);
}

TEST(scene_bed, sloped_bed_follows_its_surface_in_lattice_steps) {
  // A 1/20 slope over 0.4 m, 0.03 m thick: each column holds three particles below the
  // surface line, and the top particle of every column is surface.
  const Case c = slope_case("thickness = 0.03");
  const auto p = build_particles<2>(c);
  std::map<long, std::vector<std::pair<double, Kind>>> columns;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.flags[i] & flag::movable_bed) columns[std::lround(p.position[i][0] / 0.01 - 0.5)].push_back({p.position[i][1], p.kind[i]});
  ASSERT_EQ(columns.size(), 40u);
  for (auto& [col, parts] : columns) {
    const double x = (col + 0.5) * 0.01, top = 0.06 - x / 20;
    std::sort(parts.begin(), parts.end(), [](auto& a, auto& b) { return a.first < b.first; });
    EXPECT_GE(parts.size(), 2u);
    EXPECT_LE(parts.size(), 4u);
    for (const auto& [y, k] : parts) {
      EXPECT_LT(y, top);
      EXPECT_GT(y, top - 0.03);
    }
    EXPECT_EQ(parts.back().second, Kind::WallSurface) << "column " << col;
    EXPECT_GT(parts.back().first, top - 0.01);
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) EXPECT_EQ(parts[k].second, Kind::Dummy) << "column " << col;
  }
  // A flat bottom instead of a thickness.
  const Case d = slope_case("base = 0.0");
  const auto q = build_particles<2>(d);
  double lowest = 1;
  for (std::size_t i = 0; i < q.size(); ++i)
    if (q.flags[i] & flag::movable_bed) lowest = std::min(lowest, q.position[i][1]);
  EXPECT_NEAR(lowest, 0.005, 1e-12);
}

TEST(scene_bed, bad_beds_are_one_line_errors) {
  expect_error(with("[[bed]]\nmin = [0.0, -0.02]\nmax = [0.4, 0.05]\n[[water]]\nmin = [0.0, 0.05]\nmax = [0.2, 0.1]\n"),
               {"bad.toml:", "bed[0]", "overlaps tank[0]"});
  expect_error(with("[[bed]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.05]\n[[water]]\nmin = [0.0, 0.03]\nmax = [0.2, 0.1]\n"),
               {"bed[0] overlaps water[0]"});
  expect_error(with("[[bed]]\nsurface = [[0.0, 0.05], [0.4, 0.05]]\nmin = [0.0, 0.0]\n[[water]]\nmin = [0.0, 0.05]\nmax = [0.2, 0.1]\n"),
               {"bed[0].surface", "either surface"});
  expect_error(with("[[bed]]\nsurface = [[0.0, 0.05], [0.4, 0.05]]\n[[water]]\nmin = [0.0, 0.05]\nmax = [0.2, 0.1]\n"),
               {"bed[0].thickness", "either thickness or base"});
  expect_error(with("[[bed]]\nsurface = [[0.2, 0.05], [0.1, 0.05]]\nthickness = 0.02\n[[water]]\nmin = [0.0, 0.05]\nmax = [0.2, 0.1]\n"),
               {"bed[0].surface", "strictly increasing"});
  expect_error(with("[[bed]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.05]\n[[water]]\nmin = [0.0, 0.05]\nmax = [0.2, 0.1]\n[sediment]\nmode = \"dem\"\nresettle_speed = -1.0\n"),
               {"sediment.resettle_speed"});
  expect_error(with("[[bed]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.05]\n[[water]]\nmin = [0.0, 0.05]\nmax = [0.2, 0.1]\n[erosion]\nshear_velocity = -1.0\n"),
               {"erosion.shear_velocity"});
  expect_error(with("[[water]]\nmin = [0.0, 0.05]\nmax = [0.2, 0.1]\n[[probe]]\nname = \"d\"\ntype = \"scour_depth\"\n"),
               {"probe[0].type", "no [[bed]]"});
  expect_error(R"(
[case]
dimension = 3
[time]
end = 0.5
[particles]
spacing = 0.02
[[bed]]
min = [0.0, 0.0, 0.0]
max = [0.2, 0.2, 0.05]
[[water]]
min = [0.0, 0.0, 0.05]
max = [0.2, 0.2, 0.1]
)",
               {"bed[0]", "2D only"});
}
