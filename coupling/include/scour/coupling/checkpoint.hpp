#pragma once
// The checkpoint module: a simulation's restart state (SimulationState, with the state structs
// that each physics part exposes) to and from the named arrays of an io::Archive
// (checkpoint.h5, CONTRACT.md "Output directory"). No physics file knows the archive; this is
// the one place that names its datasets. The names and layouts are those of every checkpoint
// written since version 1 of the format (app: kCheckpointVersion).
#include "scour/coupling/simulation.hpp"
#include "scour/io/archive.hpp"

namespace scour::coupling {

// Writes the simulation's state under "sim.", "fluid.", "particles.", "erosion.", "inflow."
// and "dem.".
template <int D>
void save_checkpoint(const Simulation<D>& sim, io::Archive& a);

// Restores a state saved by save_checkpoint into a simulation built from the same case.
// Throws io::ArchiveError naming the entry when the checkpoint does not fit the case
// (dimension, sediment mode, movable bed, array sizes) or holds a non-finite value.
template <int D>
void restore_checkpoint(Simulation<D>& sim, const io::Archive& a);

}  // namespace scour::coupling
