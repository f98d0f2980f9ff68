#include "bridgelb/study/fields.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "bridgelb/core/error.hpp"

namespace bridgelb::study {

std::vector<PlaneCell> slot_plane_cells(const SlotFrame& f, double depth, const CellField& field) {
    const std::size_t cells = std::size_t(field.nx) * field.ny * field.nz;
    if (field.value.size() != cells || (!field.flags.empty() && field.flags.size() != cells))
        throw InputError(
            fmt::format("slot_plane_mean: {}×{}×{} = {} cells but {} values and {} flags", field.nx,
                        field.ny, field.nz, cells, field.value.size(), field.flags.size()));
    if (!(field.dx > 0))
        throw InputError(fmt::format("slot_plane_mean: dx must be > 0 (got {:g})", field.dx));
    const bool whole = field.lattice == std::array<int, 3>{0, 0, 0};
    const std::int64_t gx = whole ? field.nx : field.lattice[0],
                       gy = whole ? field.ny : field.lattice[1];
    const Vec3 lat = f.lateral_axis();
    const double h = field.dx / 2;
    std::vector<PlaneCell> out;
    // Every cell is tested: a sample every few hundred steps costs one pass over the block.
    for (int z = 0; z < field.nz; ++z)
        for (int y = 0; y < field.ny; ++y)
            for (int x = 0; x < field.nx; ++x) {
                const Vec3 c = field.origin + field.dx * Vec3(x + 0.5, y + 0.5, z + 0.5) - f.mouth;
                const double s = c.dot(f.along);
                if (s < depth - h || s >= depth + h) continue;
                const bool between = f.faces ? f.faces->sdf(c + f.mouth) < 0
                                             : std::abs(c.dot(f.normal)) < f.aperture_at(s) / 2;
                if (!between || std::abs(c.dot(lat)) > f.width / 2) continue;
                const std::size_t i = x + std::size_t(field.nx) * (y + std::size_t(field.ny) * z);
                if (!field.flags.empty() && field.flags[i] != 0) continue;
                const std::int64_t at =
                    (field.first[0] + x) + gx * ((field.first[1] + y) + gy * (field.first[2] + z));
                out.push_back({at, field.value[i]});
            }
    return out;
}

double mean_in_lattice_order(std::vector<PlaneCell> cells) {
    if (cells.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(cells.begin(), cells.end(),
              [](const PlaneCell& a, const PlaneCell& b) { return a.at < b.at; });
    double sum = 0;
    for (const auto& c : cells) sum += c.value;
    return sum / double(cells.size());
}

double slot_plane_mean(const SlotFrame& f, double depth, const CellField& field) {
    return mean_in_lattice_order(slot_plane_cells(f, depth, field));
}

double fracture_pressure_drop(const SlotFrame& f, const CellField& pressure) {
    const double h = pressure.dx / 2;
    return slot_plane_mean(f, h, pressure) - slot_plane_mean(f, f.length - h, pressure);
}

}  // namespace bridgelb::study
