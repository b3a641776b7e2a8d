#include "scour/coupling/bed.hpp"

#include "scour/fluid/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace scour::coupling {

MovableBed::MovableBed(const fluid::Particles<2>& p, double spacing, double reach) : l0_(spacing) {
  slot_of_id_.assign(static_cast<std::size_t>(std::max<std::int64_t>(p.next_id, 0)), -1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.flags[i] & fluid::flag::movable_bed)) continue;
    if (p.kind[i] != fluid::Kind::WallSurface && p.kind[i] != fluid::Kind::Dummy) continue;
    const auto id = p.id[i];
    if (id < 0) continue;
    if (static_cast<std::size_t>(id) >= slot_of_id_.size()) slot_of_id_.resize(static_cast<std::size_t>(id) + 1, -1);
    slot_of_id_[static_cast<std::size_t>(id)] = static_cast<int>(id_.size());
    id_.push_back(id);
    x_.push_back(p.position[i]);
  }
  index_.assign(id_.size(), -1);
  nbr_.assign(id_.size(), {});
  if (id_.empty()) return;

  // Static neighbour table: the bed never moves.
  fluid::NeighbourGrid<2> grid;
  Vec2 lo = x_[0], hi = x_[0];
  for (const auto& x : x_) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  grid.build(std::span<const Vec2>(x_), reach * (1 + 1e-9), lo, hi);
  const auto& list = grid.list();
  for (std::size_t s = 0; s < id_.size(); ++s) {
    nbr_[s].reserve(list.of(s).size() + 8);
    for (int j : list.of(s)) nbr_[s].push_back(j);
  }

  // Lattice columns: x values closer than half a spacing are one column.
  std::vector<double> xs;
  for (const auto& x : x_) xs.push_back(x[0]);
  std::sort(xs.begin(), xs.end());
  for (double x : xs)
    if (column_x_.empty() || x - column_x_.back() > 0.5 * l0_) column_x_.push_back(x);
  column_.resize(id_.size());
  column_base_.assign(column_x_.size(), std::numeric_limits<double>::infinity());
  for (std::size_t s = 0; s < id_.size(); ++s) {
    const double x = x_[s][0];
    auto it = std::lower_bound(column_x_.begin(), column_x_.end(), x - 0.5 * l0_);
    const auto c = static_cast<std::size_t>(it - column_x_.begin());
    column_[s] = static_cast<int>(c);
    column_base_[c] = std::min(column_base_[c], x_[s][1] - 0.5 * l0_);
  }
}

int MovableBed::add_slot(std::int64_t id, const Vec2& x) {
  if (id < 0) return -1;
  if (static_cast<std::size_t>(id) >= slot_of_id_.size()) slot_of_id_.resize(static_cast<std::size_t>(id) + 1, -1);
  if (slot_of_id_[static_cast<std::size_t>(id)] >= 0) return slot_of_id_[static_cast<std::size_t>(id)];
  const int s = static_cast<int>(id_.size());
  slot_of_id_[static_cast<std::size_t>(id)] = s;
  id_.push_back(id);
  x_.push_back(x);
  index_.push_back(-1);
  nbr_.emplace_back();
  nbr_.back().reserve(24);
  column_.push_back(nearest_column(x[0]));
  return s;
}

int MovableBed::nearest_column(double x) const {
  if (column_x_.empty()) return 0;
  auto it = std::lower_bound(column_x_.begin(), column_x_.end(), x);
  if (it == column_x_.end()) return static_cast<int>(column_x_.size()) - 1;
  if (it != column_x_.begin() && x - *(it - 1) < *it - x) --it;
  return static_cast<int>(it - column_x_.begin());
}

void MovableBed::move_slot(int slot, const Vec2& x, std::span<const int> near, double reach) {
  const auto s = static_cast<std::size_t>(slot);
  x_[s] = x;
  column_[s] = nearest_column(x[0]);
  auto& mine = nbr_[s];
  mine.clear();
  const double r2 = reach * reach * (1 + 1e-9);
  for (int t : near) {
    if (t == slot || t < 0) continue;
    if ((x_[static_cast<std::size_t>(t)] - x).squaredNorm() > r2) continue;
    if (std::find(mine.begin(), mine.end(), t) == mine.end()) mine.push_back(t);
    auto& theirs = nbr_[static_cast<std::size_t>(t)];
    if (std::find(theirs.begin(), theirs.end(), slot) == theirs.end()) theirs.push_back(slot);
  }
}

void MovableBed::locate(const fluid::Particles<2>& p) {
  std::fill(index_.begin(), index_.end(), -1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.flags[i] & fluid::flag::movable_bed)) continue;
    const auto id = static_cast<std::size_t>(p.id[i]);
    if (id >= slot_of_id_.size() || slot_of_id_[id] < 0) continue;
    index_[static_cast<std::size_t>(slot_of_id_[id])] = static_cast<int>(i);
  }
}

void MovableBed::set_state(State s) {
  x_.assign(s.position.begin(), s.position.end());
  column_.assign(s.column.begin(), s.column.end());
  for (std::size_t k = 0; k < nbr_.size(); ++k) nbr_[k].assign(s.neighbours[k].begin(), s.neighbours[k].end());
}

int MovableBed::slot_of(std::int64_t id) const {
  if (id < 0 || static_cast<std::size_t>(id) >= slot_of_id_.size()) return -1;
  return slot_of_id_[static_cast<std::size_t>(id)];
}

void bed_profile(const MovableBed& bed, const fluid::Particles<2>& p, std::vector<double>& z_bed) {
  const auto base = bed.column_base();
  z_bed.assign(base.begin(), base.end());
  const double half = 0.5 * bed.spacing();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.flags[i] & fluid::flag::movable_bed)) continue;
    const int s = bed.slot_of(p.id[i]);
    if (s < 0) continue;
    auto& z = z_bed[static_cast<std::size_t>(bed.column(s))];
    z = std::max(z, p.position[i][1] + half);
  }
}

std::vector<double> reference_profile(const MovableBed& bed, std::span<const Vec2> polyline,
                                      std::span<const double> initial_z) {
  if (polyline.empty()) return {initial_z.begin(), initial_z.end()};
  std::vector<double> ref;
  for (double x : bed.column_x()) {
    double z = polyline.front()[1];
    if (x >= polyline.back()[0]) z = polyline.back()[1];
    else
      for (std::size_t k = 1; k < polyline.size(); ++k)
        if (x >= polyline[k - 1][0] && x <= polyline[k][0]) {
          const double dx = polyline[k][0] - polyline[k - 1][0];
          const double w = dx > 0 ? (x - polyline[k - 1][0]) / dx : 0.0;
          z = (1 - w) * polyline[k - 1][1] + w * polyline[k][1];
          break;
        }
    ref.push_back(z);
  }
  return ref;
}

double scour_depth_max(std::span<const double> column_x, std::span<const double> reference,
                       std::span<const double> z_bed, double x_lo, double x_hi) {
  double d = 0;
  for (std::size_t c = 0; c < column_x.size(); ++c)
    if (column_x[c] >= x_lo && column_x[c] <= x_hi) d = std::max(d, reference[c] - z_bed[c]);
  return d;
}

double bed_volume(const MovableBed& bed, const fluid::Particles<2>& p, double x_lo, double x_hi) {
  long n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if ((p.flags[i] & fluid::flag::movable_bed) && p.position[i][0] >= x_lo && p.position[i][0] <= x_hi &&
        bed.slot_of(p.id[i]) >= 0)
      ++n;
  return static_cast<double>(n) * bed.spacing() * bed.spacing();
}

}  // namespace scour::coupling
