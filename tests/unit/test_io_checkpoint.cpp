// io::h5 wrappers and io::checkpoint parts: round trips, refusal of bad files, atomic writes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "bridgelb/app/checkpointing.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/io/checkpoint.hpp"
#include "bridgelb/io/hdf5.hpp"

using namespace bridgelb;
namespace fs = std::filesystem;

namespace {
// A fresh path: ctest runs each test in a process of its own and pids recur, so a folder of an
// earlier process with this pid may still hold the file (a test asserting that nothing is
// under the final name before commit then failed at random).
std::string temp_path(const std::string& leaf) {
    const fs::path dir =
        fs::temp_directory_path() / ("bridgelb_ckpt_unit_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path p = dir / leaf;
    fs::remove(p), fs::remove(p.string() + ".tmp");
    return p.string();
}
}  // namespace

TEST(Hdf5, RoundTripOfEveryElementTypeAndAttribute) {
    const std::string p = temp_path("types.h5");
    const std::vector<double> d = {1.5, -0.0, std::numeric_limits<double>::denorm_min(),
                                   std::numeric_limits<double>::quiet_NaN()};
    const std::vector<float> f = {0.25f, 3e38f};
    const std::vector<std::int64_t> i = {std::numeric_limits<std::int64_t>::min(), 0, 42};
    const std::vector<std::uint8_t> u = {0, 255, 7};
    {
        auto file = io::h5::File::create(p);
        auto g = file.create_group("g");
        g.write("d", std::span<const double>(d));
        g.write("f", std::span<const float>(f));
        g.write("i", std::span<const std::int64_t>(i));
        g.write("u", std::span<const std::uint8_t>(u));
        g.write("empty", std::span<const double>());
        g.write_text("text", std::string(100000, 'x'));  // longer than an attribute may be
        g.set_attribute("name", "power-law");
        g.set_attribute("blank", "");
        file.close();
    }
    auto file = io::h5::File::open(p);
    auto g = file.group("g");
    auto d2 = g.read<double>("d");
    ASSERT_EQ(d2.size(), d.size());
    EXPECT_EQ(std::memcmp(d2.data(), d.data(), d.size() * sizeof(double)),
              0);  // bitwise, NaN included
    EXPECT_EQ(g.read<float>("f"), f);
    EXPECT_EQ(g.read<std::int64_t>("i"), i);
    EXPECT_EQ(g.read<std::uint8_t>("u"), u);
    EXPECT_TRUE(g.read<double>("empty").empty());
    EXPECT_EQ(g.read_text("text").size(), 100000u);
    EXPECT_EQ(g.attribute("name"), "power-law");
    EXPECT_EQ(g.attribute("blank"), "");
    EXPECT_EQ(g.element_type("f"), "float32");
    EXPECT_THROW(g.read<double>("f"), InputError);  // wrong element type
    EXPECT_THROW(g.read<double>("absent"), InputError);
    EXPECT_THROW(file.group("absent"), InputError);
    EXPECT_THROW(g.attribute("absent"), InputError);
}

// A lattice's dataset written box by box (the MPI ranks' blocks, in turn, each reopening the
// file) is the dataset written whole, and any box reads back its own values.
TEST(Hdf5, BoxesOfALatticeWrittenInTurnAreTheWholeDataset) {
    const std::string p = temp_path("boxes.h5");
    const std::array<std::int64_t, 3> L{5, 4, 3};
    const std::int64_t P = 2;
    auto value = [&](std::int64_t x, std::int64_t y, std::int64_t z, std::int64_t j) {
        return 1000.0 * z + 100.0 * y + 10.0 * x + double(j) + 0.5;
    };
    auto box_values = [&](const io::h5::CellBox& b) {
        std::vector<double> v;
        for (std::int64_t z = 0; z < b.n[2]; ++z)
            for (std::int64_t y = 0; y < b.n[1]; ++y)
                for (std::int64_t x = 0; x < b.n[0]; ++x)
                    for (std::int64_t j = 0; j < P; ++j)
                        v.push_back(value(b.lo[0] + x, b.lo[1] + y, b.lo[2] + z, j));
        return v;
    };
    auto box = [&](std::array<std::int64_t, 3> lo, std::array<std::int64_t, 3> n) {
        io::h5::CellBox b;
        b.lattice = L, b.lo = lo, b.n = n, b.per_cell = P;
        return b;
    };
    // Four blocks of a 2 × 2 × 1 grid with uneven cuts, the last one first.
    const std::vector<io::h5::CellBox> blocks = {
        box({2, 1, 0}, {3, 3, 3}), box({0, 1, 0}, {2, 3, 3}), box({2, 0, 0}, {3, 1, 3}),
        box({0, 0, 0}, {2, 1, 3})};
    {
        auto file = io::h5::File::create(p);
        file.create_group("fluid");
        file.close();
    }
    for (const auto& b : blocks) {
        auto file = io::h5::File::open_for_update(p);
        auto g = file.group("fluid");
        g.write_box("v", b, std::span<const double>(box_values(b)));
        file.close();
    }
    auto file = io::h5::File::open(p);
    auto g = file.group("fluid");
    EXPECT_EQ(g.read<double>("v"), box_values(box({0, 0, 0}, L)));
    const auto inner = box({1, 1, 1}, {3, 2, 2});
    EXPECT_EQ(g.read_box<double>("v", inner), box_values(inner));
    // A box outside the lattice, or a lattice of another size, is refused.
    EXPECT_THROW(g.read_box<double>("v", box({3, 0, 0}, {3, 1, 1})), InputError);
    auto other = inner;
    other.lattice = {5, 4, 4};
    EXPECT_THROW(g.read_box<double>("v", other), InputError);
    EXPECT_THROW(g.read_box<float>("v", inner), InputError);
}

TEST(Hdf5, BadFilesAreInputErrorsNamingTheFile) {
    const std::string text = temp_path("not.h5");
    std::ofstream(text) << "plain text\n";
    const std::string missing = temp_path("missing.h5");
    for (const std::string& p : {text, missing}) {
        try {
            io::h5::File::open(p);
            FAIL() << p << " opened";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
        }
    }
}

TEST(Checkpoint, FluidRoundTripIsBitwiseAndShapeChecked) {
    lbm::Fluid<float> a(6, 5, 4), b(6, 5, 4), other(6, 5, 5);
    a.set_viscosity(0.1);
    a.initialise([](int x, int y, int z, double& rho, std::array<double, 3>& u) {
        rho = 1.0 + 0.01 * x, u = {0.01 * y, -0.005 * z, 0.0};
    });
    for (int s = 0; s < 3; ++s) a.step();
    const std::string p = temp_path("fluid.h5");
    {
        io::CheckpointWriter w(p, "fluid");
        auto g = w.part("fluid");
        io::save_fluid(g, a);
        EXPECT_TRUE(fs::exists(p + ".tmp"));
        EXPECT_FALSE(fs::exists(p));  // nothing under the final name before commit
        w.commit();
    }
    EXPECT_FALSE(fs::exists(p + ".tmp"));
    io::CheckpointReader r(p);
    b.set_viscosity(0.1);
    b.initialise(1.0, {0, 0, 0});
    io::load_fluid(r.part("fluid"), b);
    EXPECT_EQ(b.steps_taken(), 3);
    ASSERT_EQ(a.raw_populations().size(), b.raw_populations().size());
    // The checkpoint holds f*_q per interior cell, bit for bit; the ghost slots are not state
    // (the boundary sweep rebuilds them from the interior before the next collision).
    int stored_differ = 0;
    for (int q = 0; q < lbm::d3q19::Q; ++q)
        for (int z = 0; z < 4; ++z)
            for (int y = 0; y < 5; ++y)
                for (int x = 0; x < 6; ++x) {
                    const float u = a.stored_population(q, x, y, z),
                                v = b.stored_population(q, x, y, z);
                    stored_differ += std::memcmp(&u, &v, sizeof u) != 0;
                }
    EXPECT_EQ(stored_differ, 0);
    // They go on identically: after one step the interior, after the second every slot (both
    // parities' ghosts have been rewritten by then).
    a.step(), b.step();
    int differ = 0;
    for (int q = 0; q < lbm::d3q19::Q; ++q)
        for (int z = 0; z < 4; ++z)
            for (int y = 0; y < 5; ++y)
                for (int x = 0; x < 6; ++x)
                    differ += a.population(q, x, y, z) != b.population(q, x, y, z);
    EXPECT_EQ(differ, 0);
    a.step(), b.step();
    EXPECT_EQ(std::memcmp(a.raw_populations().data(), b.raw_populations().data(),
                          a.raw_populations().size_bytes()),
              0);
    EXPECT_THROW(io::load_fluid(r.part("fluid"), other), InputError);
    lbm::Fluid<double> wrong_precision(6, 5, 4);
    EXPECT_THROW(io::load_fluid(r.part("fluid"), wrong_precision), InputError);
    EXPECT_TRUE(io::compare_checkpoints(p, p).empty());
}

TEST(Checkpoint, UncommittedWriterLeavesNothingAndRotationKeepsTheNewest) {
    const std::string dir = temp_path("rot");
    fs::create_directories(dir);
    { io::CheckpointWriter w(io::checkpoint_path(dir, "run", 5), "fluid"); }  // abandoned
    EXPECT_TRUE(io::list_checkpoints(dir, "run").empty());
    EXPECT_FALSE(fs::exists(io::checkpoint_path(dir, "run", 5) + ".tmp"));
    for (long long s : {10, 20, 30, 40}) {
        io::CheckpointWriter w(io::checkpoint_path(dir, "run", s), "fluid");
        w.commit();
    }
    std::ofstream(io::checkpoint_path(dir, "run", 50) + ".tmp") << "half";  // a killed writer's
    io::prune_checkpoints(dir, "run", 2);
    auto left = io::list_checkpoints(dir, "run");
    ASSERT_EQ(left.size(), 2u);
    EXPECT_EQ(left[0], io::checkpoint_path(dir, "run", 30));
    EXPECT_EQ(left[1], io::checkpoint_path(dir, "run", 40));
    EXPECT_FALSE(fs::exists(io::checkpoint_path(dir, "run", 50) + ".tmp"));
    // A file without the completion mark is refused.
    const std::string half = temp_path("incomplete.h5");
    {
        auto f = io::h5::File::create(half);
        f.set_attribute("format", io::kCheckpointFormat);
        f.close();
    }
    EXPECT_THROW(io::CheckpointReader r(half), InputError);
}

// A restart compares the checkpoint's case with this run's, key by key
// (app::case_differences): a changed value is refused, and so is a key only one side has,
// except a key of a later bridgelb that this case does not set (it takes its default).
TEST(CheckpointCase, KeysOfALaterVersionAtTheirDefaultAreNoDifference) {
    const std::string then = "a = 1\nb = \"x\"\n";
    const std::string now = "a = 1\nb = \"x\"\nc = \"whole\"\n";
    auto unset = [](const std::string&) { return false; };
    auto set = [](const std::string& k) { return k == "c"; };
    const auto d = bridgelb::app::case_differences(then, now, unset);
    EXPECT_TRUE(d.differ.empty());
    ASSERT_EQ(d.defaulted.size(), 1u);
    EXPECT_EQ(d.defaulted[0], "c = \"whole\"");
    // the case sets the new key: the checkpoint cannot have run with it
    EXPECT_EQ(bridgelb::app::case_differences(then, now, set).differ.size(), 1u);
    // a changed value and a key this version no longer has
    const auto e =
        bridgelb::app::case_differences("a = 1\nb = \"x\"\nold = 2\n", "a = 2\nb = \"x\"\n", unset);
    ASSERT_EQ(e.differ.size(), 2u);
    EXPECT_NE(e.differ[0].find("a (checkpoint 1, now 2)"), std::string::npos) << e.differ[0];
    EXPECT_NE(e.differ[1].find("old (checkpoint 2, now absent)"), std::string::npos) << e.differ[1];
}
