#pragma once
// Particle store of the MPS fluid: a structure of arrays (DESIGN.md, "Core types").
#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <vector>

namespace scour::fluid {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

// The paper's flag E_i (PAPER.md §3). The numeric values are part of the output contract.
enum class Kind : std::int8_t { WallSurface = 0, Dummy = 1, Water = 2, Sediment = 3 };

// Per-particle property bits, independent of the kind.
namespace flag {
inline constexpr std::uint8_t movable_bed = 1u << 0;  // wall/dummy particle that erosion may pick up
inline constexpr std::uint8_t free_surface = 1u << 1; // set by the last pressure solve
// (bit 2 is unused)
inline constexpr std::uint8_t inflow = 1u << 3;       // water in an inflow's prescribed-velocity zone
// Moved by another solver (a DEM grain of the coupling): the fluid step treats it as a moving
// wall particle. It is in every neighbour sum with its own velocity, its pressure is an
// unknown, but the fluid does not move it and its own PPE row has no source term.
inline constexpr std::uint8_t driven = 1u << 4;
}  // namespace flag

// OpenMP chunk of the particle loops: static schedules hand out blocks of this many particles
// in turn. One contiguous half per thread put the seawall's bed and dummy particles (cheap
// rows, first in cell order) on one thread and the water on the other, which then did most of
// the grid, PND and gradient work while the first waited (perf, 2 threads).
inline constexpr int kParticleChunk = 128;

inline bool moves(Kind k) { return k == Kind::Water || k == Kind::Sediment; }
// Moved by the fluid step: a moving kind that no other solver drives.
inline bool fluid_moves(Kind k, std::uint8_t f) { return moves(k) && !(f & flag::driven); }
// Particles whose pressure is an unknown of the Poisson equation (PAPER.md §3 table).
inline bool has_pressure(Kind k) { return k != Kind::Dummy; }

template <int D>
struct Particles {
  std::vector<Vec<D>> position;
  std::vector<Vec<D>> velocity;
  std::vector<double> pressure;
  std::vector<double> pnd;  // particle number density at the last evaluation
  std::vector<Kind> kind;
  std::vector<std::uint8_t> flags;
  std::vector<std::int64_t> id;  // stable for the life of a particle
  std::int64_t next_id = 0;

  std::size_t size() const { return position.size(); }

  void reserve(std::size_t n);
  std::size_t add(const Vec<D>& x, const Vec<D>& u, Kind k, std::uint8_t f = 0);
  // Keeps only particles with keep[i] != 0, preserving order. Returns the number removed.
  std::size_t compact(std::span<const std::uint8_t> keep);
  // Reorders every array so that new index k holds old particle order[k].
  void permute(std::span<const int> order, Particles& scratch);
  std::size_t count(Kind k) const;
};

extern template struct Particles<2>;
extern template struct Particles<3>;

}  // namespace scour::fluid
