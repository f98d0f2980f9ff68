// Plane means over the fracture cross-section (include/bridgelb/study/fields.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "bridgelb/core/error.hpp"
#include "bridgelb/study/fields.hpp"

using namespace bridgelb;
using namespace bridgelb::study;

namespace {

// 10 × 20 × 4 cells of 0.1 m from (0, 0, −0.2): z centres −0.15, −0.05, 0.05, 0.15.
// The slot: mouth (0.5, 0.5, 0), flow +y, aperture 0.2 (the two middle z layers), width 0.6
// (x centres 0.25 … 0.75: six columns), length 1.
struct Box {
    int nx = 10, ny = 20, nz = 4;
    double dx = 0.1;
    Vec3 origin{0, 0, -0.2};
    std::vector<double> value;
    std::vector<std::uint8_t> flags;
    Box() : value(nx * ny * nz), flags(nx * ny * nz, 0) {
        for (int z = 0; z < nz; ++z)
            for (int y = 0; y < ny; ++y)
                for (int x = 0; x < nx; ++x) {
                    const Vec3 c = origin + dx * Vec3(x + 0.5, y + 0.5, z + 0.5);
                    value[at(x, y, z)] = 3 * c.y() + c.x() + (std::abs(c.z()) > 0.1 ? 1e6 : 0.0);
                }
    }
    std::size_t at(int x, int y, int z) const {
        return x + std::size_t(nx) * (y + std::size_t(ny) * z);
    }
    CellField field() const { return {origin, dx, nx, ny, nz, value, flags}; }
};

SlotFrame frame() {
    SlotFrame f;
    f.mouth = Vec3(0.5, 0.5, 0), f.along = Vec3(0, 1, 0), f.normal = Vec3(0, 0, 1);
    f.aperture = 0.2, f.width = 0.6, f.length = 1.0;
    return f;
}

}  // namespace

TEST(StudyFields, PlaneMeanOverTheSlotCrossSection) {
    Box b;
    // depth 0.05 → the y = 0.55 layer; mean of 3y + x over x = 0.25…0.75 is 1.65 + 0.5. The
    // z layers outside the aperture carry +1e6 and must be left out.
    EXPECT_NEAR(slot_plane_mean(frame(), 0.05, b.field()), 2.15, 1e-12);
    // Δp = (3·0.55 + 0.5) − (3·1.45 + 0.5) = −2.7
    EXPECT_NEAR(fracture_pressure_drop(frame(), b.field()), -2.7, 1e-12);
    // A solid cell is left out: with x = 0.25 at y = 0.55, z = ±0.05 solid, the mean of x is 0.55.
    b.flags[b.at(2, 5, 1)] = b.flags[b.at(2, 5, 2)] = 1;
    b.value[b.at(2, 5, 1)] = b.value[b.at(2, 5, 2)] = -1e9;
    EXPECT_NEAR(slot_plane_mean(frame(), 0.05, b.field()), 1.65 + 0.55, 1e-12);
    // Past the lattice: nothing to average.
    EXPECT_TRUE(std::isnan(slot_plane_mean(frame(), 5.0, b.field())));
}

TEST(StudyFields, RefusesMismatchedArrays) {
    Box b;
    CellField f = b.field();
    f.nx = 11;
    EXPECT_THROW(slot_plane_mean(frame(), 0.05, f), InputError);
    f = b.field();
    f.dx = 0;
    EXPECT_THROW(slot_plane_mean(frame(), 0.05, f), InputError);
}

// A run on MPI ranks takes each block's plane cells and sums the gathered ones in the lattice's
// order: the blocks of a 2 × 3 × 2 grid, in any order, give the whole field's bits.
TEST(StudyFields, BlocksPlaneCellsGiveTheWholeFieldsMean) {
    Box b;
    for (std::size_t i = 0; i < b.value.size(); ++i) b.value[i] += 1e-3 * std::sin(double(i));
    const SlotFrame f = frame();
    const double whole = slot_plane_mean(f, 0.05, b.field());
    const int cuts[3][4] = {{0, 4, 10, 0}, {0, 5, 13, 20}, {0, 3, 4, 0}};
    const int parts[3] = {2, 3, 2};
    std::vector<PlaneCell> gathered;
    std::vector<double> value;
    std::vector<std::uint8_t> flags;
    for (int cz = parts[2] - 1; cz >= 0; --cz)  // the blocks in reverse order
        for (int cy = parts[1] - 1; cy >= 0; --cy)
            for (int cx = parts[0] - 1; cx >= 0; --cx) {
                const int lo[3] = {cuts[0][cx], cuts[1][cy], cuts[2][cz]};
                const int n[3] = {cuts[0][cx + 1] - lo[0], cuts[1][cy + 1] - lo[1],
                                  cuts[2][cz + 1] - lo[2]};
                value.clear(), flags.clear();
                for (int z = 0; z < n[2]; ++z)
                    for (int y = 0; y < n[1]; ++y)
                        for (int x = 0; x < n[0]; ++x) {
                            value.push_back(b.value[b.at(lo[0] + x, lo[1] + y, lo[2] + z)]);
                            flags.push_back(b.flags[b.at(lo[0] + x, lo[1] + y, lo[2] + z)]);
                        }
                CellField blk{b.origin + b.dx * Vec3(lo[0], lo[1], lo[2]),
                              b.dx,
                              n[0],
                              n[1],
                              n[2],
                              value,
                              flags,
                              {lo[0], lo[1], lo[2]},
                              {b.nx, b.ny, b.nz}};
                const auto mine = slot_plane_cells(f, 0.05, blk);
                gathered.insert(gathered.end(), mine.begin(), mine.end());
            }
    EXPECT_EQ(gathered.size(), 12u);  // six columns, two z layers
    std::vector<std::int64_t> at, whole_at;
    for (const auto& c : gathered) at.push_back(c.at);
    for (const auto& c : slot_plane_cells(f, 0.05, b.field())) whole_at.push_back(c.at);
    std::sort(at.begin(), at.end());
    EXPECT_EQ(at, whole_at);  // each cell by its index in the whole lattice
    EXPECT_EQ(mean_in_lattice_order(gathered), whole);
    EXPECT_NEAR(whole, 2.15, 1e-3);
}

// A tapered slot (aperture 0.4 at the mouth, 0.2 at the outlet, linear): the cross-section is
// the local one, all four z layers near the mouth (h = 0.39), the middle two near the outlet.
TEST(StudyFields, PlaneMeanFollowsATaperedAperture) {
    Box b;
    SlotFrame f = frame();
    f.aperture = 0.4;
    f.profile = {.mouth = 0.4, .tip = 0.2, .length = 1.0, .taper = geometry::Taper::linear};
    EXPECT_NEAR(slot_plane_mean(f, 0.05, b.field()), 2.15 + 0.5e6, 1e-6);
    EXPECT_NEAR(slot_plane_mean(f, 0.95, b.field()), 3 * 1.45 + 0.5, 1e-12);
    EXPECT_NEAR(f.volume(), 0.3 * 1.0 * 0.6, 1e-15);  // mean aperture × length × width
}

// Rough faces (the upper one raised by 0.1 everywhere): the cross-section is the fluid between
// them, three z layers instead of two.
TEST(StudyFields, PlaneMeanBetweenRoughFaces) {
    Box b;
    SlotFrame f = frame();
    auto faces = std::make_shared<geometry::RoughFaces>();
    faces->upper = geometry::HeightField(16, 16, 0.1, std::vector<double>(256, 0.1));
    faces->lower = geometry::HeightField(16, 16, 0.1, std::vector<double>(256, 0.0));
    f.faces = geometry::make_rough_slab(0.5, {.mouth = 0.2, .tip = 0.2, .length = 1.0}, faces);
    EXPECT_NEAR(slot_plane_mean(f, 0.05, b.field()), 2.15 + 1e6 / 3, 1e-6);
}
