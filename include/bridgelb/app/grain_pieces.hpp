#pragma once
// Grain frames on MPI ranks: each rank writes its own grains (or its contacts) as one piece,
// STEM_pRANK.vtp, and rank 0 the STEM.pvtp that joins them (io::write_pvtp), which the .pvd
// series lists; ParaView opens the frame as one data set, and no rank writes another's grains.
#include <functional>
#include <string>

#include "bridgelb/dem/output.hpp"

namespace bridgelb::app {

/// Calls write_mine with this rank's piece path (dir/STEM_pRANK.vtp), then, once every rank's
/// piece exists, rank 0 writes dir/STEM.pvtp declaring the arrays its own piece holds (every
/// piece must hold the same). Returns "STEM.pvtp", the name the series lists. Collective.
std::string write_grain_pieces(
    const std::string& dir, const std::string& stem,
    const std::function<dem::PolyArrays(const std::string&)>& write_mine);

}  // namespace bridgelb::app
