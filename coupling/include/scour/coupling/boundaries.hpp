#pragma once
// Open boundaries (2D): an inflow that generates water particles at a vertical inlet line,
// and a tailwater outflow that removes particles past a seaward boundary above a prescribed
// level history. Both are general: any 2D case may name them (docs/theory.md, "Open
// boundaries"). Every particle they add or remove is counted by the caller.
#include "scour/fluid/particles.hpp"

#include <limits>
#include <span>
#include <vector>

namespace scour::coupling {

// Water enters through the vertical line x = base.x, from base.y up to base.y + depth, moving
// towards +x. The depth is rounded to whole particle rows; with a prescribed discharge the
// velocity is q / (rows l0), so the particle flux carries exactly q whatever the rounding.
// Particles within `buffer` spacings downstream of the line move with the prescribed velocity
// (a piston zone that gives the first free particles full kernel support); past it they are
// ordinary water.
struct InflowSpec {
  double x = 0;          // m, the inlet line
  double base = 0;       // m, level of the bed at the inlet
  double depth = 0;      // m, water depth at the inlet (> 0)
  double velocity = 0;   // m/s, used when discharge <= 0
  double discharge = 0;  // m²/s; > 0: velocity = discharge / (rows l0)
  double buffer = 4;     // spacings of the prescribed-velocity zone
  double start = 0;      // s, generation starts
  double end = std::numeric_limits<double>::infinity();  // s, generation stops
  void validate(double spacing) const;  // throws std::invalid_argument naming the key
};

class Inflow {
 public:
  Inflow(const InflowSpec& s, double spacing);

  int rows() const { return rows_; }
  double velocity() const { return u_; }
  // Particles this inflow will generate from t0 to t1 at most (for reserving storage).
  std::size_t max_generated(double t0, double t1) const;

  // Flags the water particles already inside the buffer zone (the initial fill) and takes
  // the position of the most upstream of them as the last generated column.
  void adopt(fluid::Particles<2>& p);
  // After a fluid step from `before` (same particle order) to `p` over [t - dt, t]:
  // buffer particles get the prescribed velocity and position, those past the buffer are
  // released, and new columns are generated once the last one has moved a spacing away
  // from the line. Returns the number of particles generated. Allocation-free once `p`
  // has the capacity for them.
  std::size_t apply(fluid::Particles<2>& p, const fluid::Particles<2>& before, double t, double dt);
  // Sediment inside the buffer zone (a grain thrown upstream onto the piston) is marked for
  // removal (keep = 0): the piston's prescribed water cannot make room for it, and a new column
  // would be generated on top of it. Returns the number marked.
  std::size_t mark_sediment(const fluid::Particles<2>& p, std::span<std::uint8_t> keep) const;

  // The only state that changes (restart): the x of the last generated column.
  double last_column() const { return x_last_; }
  void set_last_column(double x) { x_last_ = x; }

 private:
  double buffer_end() const { return s_.x + s_.buffer * l0_; }  // x where the piston zone ends
  InflowSpec s_;
  double l0_;
  int rows_;
  double u_;
  double x_last_;  // x of the last generated column (moves with the prescribed velocity)
};

// Level history: a table of (time s, level m), interpolated linearly, held beyond its ends.
double table_value(std::span<const fluid::Vec<2>> table, double t);

// The seaward boundary x = `x`: moving particles past it and above the level of the table at
// the current time are removed (a sink whose top follows the tailwater history: the water
// beyond the boundary is cut to the prescribed level, and the water before it drains towards
// it as it would towards a falling sea).
struct OutflowSpec {
  double x = 0;                       // m
  std::vector<fluid::Vec<2>> level;   // (t, z) rows, t strictly increasing, at least one
  void validate() const;              // throws std::invalid_argument naming the key
};

// Marks for removal (keep[i] = 0) the moving particles of `p` beyond the boundary and above
// the level at time t; returns how many it marked that were not marked already.
std::size_t mark_outflow(const OutflowSpec& s, const fluid::Particles<2>& p, double t,
                         std::span<std::uint8_t> keep);

}  // namespace scour::coupling
