#pragma once
// What `bridgelb run` passes to a mode's driver besides the case.
#include <array>
#include <string>

namespace bridgelb::app {
struct RunOptions {
    std::string out_dir;   ///< output folder (created by the caller, known writable)
    int threads = 0;       ///< OpenMP threads (already applied)
    bool progress = true;  ///< print the live progress line
    std::string restart;   ///< checkpoint to continue from (empty: fresh start)
    bool verbose = true;   ///< the start line (stderr) and the closing verdict (stdout)
    std::array<int, 3> ranks_grid{0, 0, 0};  ///< --ranks-grid (MPI); {0, 0, 0}: automatic
    bool divide_grains = false;              ///< --grains divided (MPI, coupled runs)
};
}  // namespace bridgelb::app
