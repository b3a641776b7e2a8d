// Case files: defaults, overrides, and one-line errors naming the key and line (CONTRACT.md).
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"
#include "scour/scene/keys.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace scour::scene;

namespace {

const char* kMinimal = R"(
[time]
end = 0.5
[particles]
spacing = 0.02
[[tank]]
min = [0.0, 0.0]
max = [0.4, 0.4]
[[water]]
min = [0.0, 0.0]
max = [0.2, 0.2]
)";

// Expects load_case_text to fail with a message containing every fragment.
void expect_error(const std::string& text, std::initializer_list<std::string> fragments,
                  const std::vector<Override>& o = {}) {
  try {
    load_case_text(text, "bad.toml", o);
    FAIL() << "accepted a bad case; expected an error with '" << *fragments.begin() << "'";
  } catch (const CaseError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << "message is not one line: " << m;
    for (const auto& f : fragments) EXPECT_NE(m.find(f), std::string::npos) << "'" << f << "' not in: " << m;
  }
}

std::string with(const std::string& extra) { return std::string(kMinimal) + extra; }

}  // namespace

TEST(scene_case, minimal_case_gets_every_default) {
  const Case c = load_case_text(kMinimal, "cases/mini.toml");
  EXPECT_EQ(c.name, "mini");
  EXPECT_EQ(c.dimension, 2);
  EXPECT_DOUBLE_EQ(c.time_end, 0.5);
  EXPECT_DOUBLE_EQ(c.fluid.spacing, 0.02);
  EXPECT_DOUBLE_EQ(c.fluid.density, 1000.0);
  EXPECT_DOUBLE_EQ(c.fluid.re_pnd, 2.1);
  EXPECT_DOUBLE_EQ(c.fluid.re_lap, 3.1);
  EXPECT_DOUBLE_EQ(c.fluid.surface_beta, 0.97);
  EXPECT_DOUBLE_EQ(c.fluid.gravity[1], -9.81);
  EXPECT_EQ(c.scheme, "paper");
  EXPECT_EQ(c.fluid.scheme.gradient, scour::fluid::Gradient::Min);
  ASSERT_EQ(c.tanks.size(), 1u);
  EXPECT_EQ(c.tanks[0].layers, 3);
  // The resolved case lists the defaults and re-reads to the same case.
  EXPECT_NE(c.resolved_toml.find("re_laplacian = 3.1"), std::string::npos);
  const Case again = load_case_text(c.resolved_toml, "resolved.toml");
  EXPECT_EQ(again.resolved_toml, c.resolved_toml);
}

TEST(scene_case, set_overrides_keys_with_validation) {
  const Case c = load_case_text(kMinimal, "m.toml",
                                {parse_override("time.end=0.25"), parse_override("fluid.gradient=paper"),
                                 parse_override("solver.type=cholmod"), parse_override("fluid.density=998.2")});
  EXPECT_DOUBLE_EQ(c.time_end, 0.25);
  EXPECT_EQ(c.fluid.scheme.gradient, scour::fluid::Gradient::Paper);
  EXPECT_EQ(c.fluid.solver.type, scour::fluid::SolverType::Cholmod);
  EXPECT_DOUBLE_EQ(c.fluid.density, 998.2);
  expect_error(kMinimal, {"--set fluid.density", "got -1"}, {parse_override("fluid.density=-1")});
  expect_error(kMinimal, {"--set fluid.densty", "unknown key", "fluid.density"}, {parse_override("fluid.densty=1")});
  EXPECT_THROW(parse_override("time.end"), CaseError);
  EXPECT_THROW(parse_override("=3"), CaseError);
}

TEST(scene_case, bad_inputs_give_one_line_errors) {
  expect_error("[time\nend = 1", {"bad.toml:1", "TOML syntax error"});
  expect_error(with("[fluid]\ndensity = -5.0\n"), {"bad.toml:13", "fluid.density", "> 0", "got -5"});
  expect_error(with("[fluid]\ndensity = \"heavy\"\n"), {"fluid.density", "expected a number", "string"});
  expect_error(with("[fluid]\ndensityy = 1000.0\n"), {"bad.toml:13", "unknown key", "did you mean 'fluid.density'"});
  expect_error(with("[fluid]\ngradient = \"fancy\"\n"), {"fluid.gradient", "expected one of paper|min", "fancy"});
  expect_error(with("[time]\ncourant = 0.2\n"), {"time"});  // duplicate table is a TOML error
  {
    std::string no_end = kMinimal;
    const auto at = no_end.find("end = 0.5\n");
    no_end.erase(at, 10);
    expect_error(no_end, {"time.end", "required key is missing"});
  }
  expect_error(with("[[probe]]\nname = \"p\"\ntype = \"nonsense\"\n"), {"probe[0].type", "expected one of"});
  expect_error(with("[[probe]]\nname = \"time\"\ntype = \"front\"\n"), {"probe[0].name", "built-in column"});
  expect_error(with("[[probe]]\nname = \"a\"\ntype = \"front\"\n[[probe]]\nname = \"a\"\ntype = \"front\"\n"),
               {"probe[1].name", "duplicate"});
  expect_error(with("[[water]]\nmin = [0.3, 0.1]\nmax = [0.1, 0.2]\n"), {"water[1].max", "empty box"});
  expect_error(with("[[water]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.1, 0.2, 0.1]\n"), {"water[1].min", "array of 2 numbers"});
  expect_error(with("[case]\ndimension = 4\n"), {"case.dimension", "[2, 3]", "got 4"});
  expect_error(with("[fluid]\nre_pnd = 3.0\nre_laplacian = 2.5\n"), {"fluid.re_laplacian", ">= re_pnd"});
  expect_error(with("[[wall]]\npoints = [[0.0, 0.0]]\n"), {"wall[0].points", "at least 2 points"});
  expect_error(with("[solver]\ntolerance = 2.0\n"), {"solver.tolerance", "(0, 1)"});
  expect_error(with("[walls]\nlayers = 1\n"), {"walls.layers", "[2, 8]"});
  expect_error(with("[domain]\nmin = [0.1, 0.1]\nmax = [0.3, 0.3]\n"), {"water[0]", "outside the domain"});
  expect_error("[time]\nend = 1.0\n[particles]\nspacing = 0.01\n", {"water", "no [[water]] box"});
}

TEST(scene_case, bad_erosion_window_keys_give_one_line_errors) {
  expect_error(with("[erosion]\nwindow = \"clock\"\n"), {"erosion.window", "time|steps", "clock"});
  expect_error(with("[erosion]\nsample_interval = 0.0\n"), {"erosion.sample_interval", "[1e-06, 0.1]", "got 0"});
  expect_error(with("[erosion]\nshear_window = -0.01\n"), {"erosion.shear_window", "[0, 1]"});
  expect_error(with("[erosion]\nimpact_window = 2.0\n"), {"erosion.impact_window", "[0, 1]", "got 2"});
  expect_error(with("[erosion]\nimpact_window = \"long\"\n"), {"erosion.impact_window", "expected a number"});
  // The steps form stays one key away, and the time keys are read in both modes.
  const Case c = load_case_text(with("[erosion]\nwindow = \"steps\"\nsample_interval = 1e-3\n"), "ok.toml");
  EXPECT_EQ(c.erosion.window, scour::coupling::WindowMode::Steps);
  EXPECT_EQ(c.erosion.sample_interval, 1e-3);
}

TEST(scene_case, more_bad_inputs_give_one_line_errors) {
  expect_error(with("[[tank]]\nmin = [0.0, 0.0]\nmax = [0.1, 0.1]\nlayers = 9\n"), {"tank[1].layers", "[2, 8]"});
  expect_error(with("[[probe]]\nname = \"p\"\ntype = \"front\"\nmin = [0.0]\n"), {"probe[0].min", "array of 2 numbers"});
  expect_error(with("[sediment]\nmode = \"dem\"\nadded_mass = 3.0\n"), {"sediment.added_mass"});
  expect_error(with("[sediment]\nmode = \"sand\"\n"), {"sediment.mode", "pickup|dem"});
  expect_error(with("[[sediment_box]]\nmin = [0.1, 0.1]\nmax = [0.2, 0.2]\nstride = 0\n"), {"sediment_box[0].stride"});
  expect_error(with("[[wall]]\npoints = [[0.0, 0.5], [0.4, 0.5]]\nfluid_side = \"up\"\n"), {"wall[0].fluid_side", "left|right"});
  expect_error("[time]\nend = 0.5\ncourant = 0.0\n[particles]\nspacing = 0.02\n", {"time.courant", "(0, 1]", "got 0"});
  expect_error("[time]\nend = 0.5\n[particles]\nspacing = \"0.01\"\n", {"particles.spacing", "expected a number", "string"});
  expect_error(with("[output]\nsnapshot_interval = -1.0\n"), {"output.snapshot_interval", "> 0"});
  expect_error(with("[fluidd]\ndensity = 1000.0\n"), {"unknown key", "fluidd"});
  expect_error(kMinimal, {"--set water.0.min", "is not a table"}, {parse_override("water.0.min=[0.0, 0.0]")});
  expect_error("[time]\nend = 0.5\n[particles]\nspacing = 0.02\n[water]\nmin = [0.0, 0.0]\nmax = [0.1, 0.1]\n",
               {"water", "array of tables [[water]]"});
  expect_error(with("[fluid]\ngravity = [0.0, -9.81, 0.0]\n"), {"fluid.gravity", "array of 2 numbers"});
  expect_error(with("[[wall]]\npoints = [[0.0, 0.5], [0.4, 0.5]]\nremove_at = 0.0\n"), {"wall[0].remove_at", "dry granular"});
  expect_error(with("[grains]\ndensity = 2650.0\n"), {"water", "dry granular case"});
  expect_error(with("[case]\ndimension = 3\n"), {"array of 3 numbers"});  // 2D vectors in a 3D case
}

TEST(scene_case, overlapping_geometry_is_rejected) {
  // A water box that crosses the tank wall.
  const Case c = load_case_text(with("[[water]]\nmin = [0.3, 0.0]\nmax = [0.5, 0.1]\n"), "bad.toml");
  try {
    build_particles<2>(c);
    FAIL() << "overlap accepted";
  } catch (const CaseError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("water[1]"), std::string::npos) << m;
    EXPECT_NE(m.find("overlaps tank[0]"), std::string::npos) << m;
  }
  // Two water boxes on top of each other.
  const Case c2 = load_case_text(with("[[water]]\nmin = [0.1, 0.1]\nmax = [0.3, 0.3]\n"), "bad.toml");
  EXPECT_THROW(build_particles<2>(c2), CaseError);
}

TEST(scene_case, tank_has_surface_and_dummy_layers) {
  const Case c = load_case_text(kMinimal, "m.toml");
  const auto p = build_particles<2>(c);
  // Inner 0.4 x 0.4 at l0 = 0.02: 20 x 20 cells; 3 layers on floor and both sides, open top.
  const std::size_t water = 10 * 10;
  const std::size_t wall_surface = 20 + 2 * 20 + 2;  // floor, sides, the two floor corners
  const std::size_t all_walls = (20 + 6) * 3 + 2 * 3 * 20;
  EXPECT_EQ(p.count(scour::fluid::Kind::Water), water);
  EXPECT_EQ(p.count(scour::fluid::Kind::WallSurface), wall_surface);
  EXPECT_EQ(p.count(scour::fluid::Kind::WallSurface) + p.count(scour::fluid::Kind::Dummy), all_walls);
  // Ids are unique and stable: 0..N-1 in creation order.
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.id[i], static_cast<std::int64_t>(i));
}

TEST(scene_case, polyline_wall_layers_lie_behind_the_face) {
  WallLine w;
  w.points = {{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}};  // fluid on the left (above)
  w.layers = 3;
  std::vector<Vec3> pts;
  std::vector<int> layer;
  wall_line_points(w, 0.1, pts, layer);
  ASSERT_EQ(pts.size(), 3u * 11u);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(pts[i][1], -(layer[i] - 0.5) * 0.1, 1e-12);
  // A 1:20 slope keeps the surface layer half a spacing behind the face.
  w.points = {{0.0, 0.0, 0.0}, {2.0, -0.1, 0.0}};
  pts.clear();
  layer.clear();
  wall_line_points(w, 0.01, pts, layer);
  const double nx = -0.1 / std::hypot(2.0, 0.1), ny = -2.0 / std::hypot(2.0, 0.1);  // outward normal
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = pts[i][0] * nx + pts[i][1] * ny;  // signed distance behind the face line
    EXPECT_NEAR(d, (layer[i] - 0.5) * 0.01, 1e-9);
  }
}

TEST(scene_case, every_key_is_documented_in_the_user_guide) {
  std::ifstream f(std::string(SCOUR_SOURCE_DIR) + "/docs/user-guide.md");
  ASSERT_TRUE(f) << "docs/user-guide.md missing";
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string guide = ss.str();
  for (const auto& k : case_keys()) {
    std::string quoted(1, '`');
    quoted.append(k.key).push_back('`');
    EXPECT_NE(guide.find(quoted), std::string::npos) << k.key << " is not in the user guide";
  }
}
