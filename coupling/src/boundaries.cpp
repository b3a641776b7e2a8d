#include "scour/coupling/boundaries.hpp"

#include "scour/coupling/keys.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace scour::coupling {

using fluid::Kind;
namespace flag = fluid::flag;

void InflowSpec::validate(double spacing) const {
  using core::require;
  require(depth >= 0.5 * spacing, "inflow[].depth", depth, "at least half a spacing (one particle row)");
  require(!(discharge > 0 && velocity != 0), "inflow[].velocity", velocity, "0 with a discharge (either, not both)");
  require(discharge > 0 || velocity > 0, "inflow[].velocity", velocity, "> 0, or a discharge > 0");
  require(key::inflow_buffer, buffer);
  require(end > start, "inflow[].end", end, "> start");
}

Inflow::Inflow(const InflowSpec& s, double spacing) : s_(s), l0_(spacing) {
  s_.validate(spacing);
  rows_ = std::max(1, static_cast<int>(std::lround(s_.depth / l0_)));
  u_ = s_.discharge > 0 ? s_.discharge / (rows_ * l0_) : s_.velocity;
  x_last_ = s_.x + 1.5 * l0_;  // nothing generated yet: the first column appears at once
}

std::size_t Inflow::max_generated(double t0, double t1) const {
  const double active = std::max(0.0, std::min(t1, s_.end) - std::max(t0, s_.start));
  return static_cast<std::size_t>(rows_) * (static_cast<std::size_t>(std::ceil(u_ * active / l0_)) + 2);
}

void Inflow::adopt(fluid::Particles<2>& p) {
  const double x_end = buffer_end();
  const double top = s_.base + rows_ * l0_;
  bool any = false;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& x = p.position[i];
    if (p.kind[i] != Kind::Water || x[0] < s_.x || x[0] > x_end || x[1] < s_.base || x[1] > top) continue;
    p.flags[i] |= flag::inflow;
    p.velocity[i] = fluid::Vec<2>(u_, 0.0);
    x_last_ = any ? std::min(x_last_, x[0]) : x[0];
    any = true;
  }
}

std::size_t Inflow::apply(fluid::Particles<2>& p, const fluid::Particles<2>& before, double t, double dt) {
  const double x_end = buffer_end();
  const fluid::Vec<2> u(u_, 0.0);
  const std::size_t n = std::min(p.size(), before.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!(p.flags[i] & flag::inflow)) continue;
    if (p.kind[i] != Kind::Water) {
      p.flags[i] &= static_cast<std::uint8_t>(~flag::inflow);
      continue;
    }
    // The piston zone: the prescribed kinematics override what the fluid step did.
    p.velocity[i] = u;
    p.position[i] = before.position[i] + dt * u;
    if (p.position[i][0] > x_end) p.flags[i] &= static_cast<std::uint8_t>(~flag::inflow);
  }
  const bool active = t > s_.start && t - dt < s_.end;
  if (!active) {
    x_last_ = s_.x + 1.5 * l0_;
    return 0;
  }
  x_last_ += dt * u_;
  std::size_t made = 0;
  const double first = s_.x + 0.5 * l0_ - 1e-9 * l0_;
  while (x_last_ - l0_ >= first) {
    x_last_ -= l0_;
    for (int j = 0; j < rows_; ++j) {
      p.add(fluid::Vec<2>(x_last_, s_.base + (j + 0.5) * l0_), u, Kind::Water, flag::inflow);
      ++made;
    }
  }
  return made;
}

std::size_t Inflow::mark_sediment(const fluid::Particles<2>& p, std::span<std::uint8_t> keep) const {
  const double x_end = buffer_end();
  const double top = s_.base + (rows_ + 0.5) * l0_;  // the piston's top row, and half a spacing above it
  std::size_t marked = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!keep[i] || p.kind[i] != Kind::Sediment) continue;
    const auto& x = p.position[i];
    if (x[0] >= s_.x && x[0] <= x_end && x[1] >= s_.base && x[1] <= top) {
      keep[i] = 0;
      ++marked;
    }
  }
  return marked;
}

double table_value(std::span<const fluid::Vec<2>> table, double t) {
  if (table.empty()) return 0.0;
  if (t <= table.front()[0]) return table.front()[1];
  for (std::size_t k = 1; k < table.size(); ++k)
    if (t <= table[k][0]) {
      const double w = (t - table[k - 1][0]) / (table[k][0] - table[k - 1][0]);
      return (1 - w) * table[k - 1][1] + w * table[k][1];
    }
  return table.back()[1];
}

void OutflowSpec::validate() const {
  core::require(!level.empty(), "outflow[].level", 0, "at least one [time, level] row");
  for (std::size_t k = 1; k < level.size(); ++k)
    core::require(level[k][0] > level[k - 1][0], "outflow[].level", level[k][0],
                  "strictly increasing times (row " + std::to_string(k + 1) + ")");
}

std::size_t mark_outflow(const OutflowSpec& s, const fluid::Particles<2>& p, double t, std::span<std::uint8_t> keep) {
  const double z = table_value(s.level, t);
  std::size_t marked = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!keep[i] || !fluid::moves(p.kind[i])) continue;
    if (p.position[i][0] > s.x && p.position[i][1] > z) {
      keep[i] = 0;
      ++marked;
    }
  }
  return marked;
}

}  // namespace scour::coupling
