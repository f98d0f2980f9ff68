#include "bridgelb/app/grain_pieces.hpp"

#include <fmt/format.h>

#include <vector>

#include "bridgelb/io/vtk_image.hpp"
#include "bridgelb/parallel/comm.hpp"

namespace bridgelb::app {

std::string write_grain_pieces(
    const std::string& dir, const std::string& stem,
    const std::function<dem::PolyArrays(const std::string&)>& write_mine) {
    auto piece = [&](int r) { return fmt::format("{}_p{}.vtp", stem, r); };
    const dem::PolyArrays arrays = write_mine(dir + "/" + piece(parallel::rank()));
    parallel::barrier();  // the pieces exist before the index names them
    const std::string index = stem + ".pvtp";
    if (parallel::rank() == 0) {
        std::vector<std::string> pieces;
        for (int r = 0; r < parallel::size(); ++r) pieces.push_back(piece(r));
        io::write_pvtp(dir + "/" + index, arrays, pieces);
    }
    return index;
}

}  // namespace bridgelb::app
