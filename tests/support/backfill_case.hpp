// cases/backfill.toml with its grain release shifted, shared by the backfill tests
// (docs/coupling.md section 6): a grain is d = l0 = a tenth of the hole, so one grain more or
// less in a column decides the final depth, and one release alone says little.
#pragma once

#include "run_scour.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace scour::testing {

// Writes dir/backfill.toml: cases/backfill.toml with its [[sediment_box]] corners moved by
// (dx, dz) metres; returns its path.
inline fs::path shifted_backfill_case(const fs::path& dir, double dx, double dz) {
  std::ifstream in(case_file("backfill.toml"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const auto box = text.find("[[sediment_box]]");
  const auto next = text.find("\n[", box + 1);
  std::string block = text.substr(box, next - box);
  const std::regex corner(R"((min|max) = \[([-0-9.e]+), ([-0-9.e]+)\])");
  std::string out;
  auto it = std::sregex_iterator(block.begin(), block.end(), corner);
  std::size_t last = 0;
  int corners = 0;
  for (; it != std::sregex_iterator(); ++it, ++corners) {
    const std::smatch& m = *it;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s = [%.6g, %.6g]", m[1].str().c_str(), std::stod(m[2]) + dx, std::stod(m[3]) + dz);
    out += block.substr(last, static_cast<std::size_t>(m.position(0)) - last) + buf;
    last = static_cast<std::size_t>(m.position(0) + m.length(0));
  }
  EXPECT_EQ(corners, 2) << "the case's sediment_box must have min and max";
  out += block.substr(last);
  fs::create_directories(dir);
  const fs::path file = dir / "backfill.toml";
  std::ofstream(file) << text.substr(0, box) << out << text.substr(next);
  return file;
}

}  // namespace scour::testing
