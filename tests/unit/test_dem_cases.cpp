// Every tests/bad_cases/dem_*.toml must be refused by the DEM set-up with an InputError that
// contains its "# expect:" fragment (the same files the command-line bad-input test runs), and
// every cases/dem/*.toml must set up cleanly.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "bridgelb/config/case.hpp"
#include "bridgelb/core/error.hpp"
#include "bridgelb/dem/setup.hpp"

using namespace bridgelb;
namespace fs = std::filesystem;

TEST(DemCases, BadCasesAreRefusedWithTheirMessage) {
    int n = 0;
    for (auto& e : fs::directory_iterator(fs::path(BRIDGELB_SOURCE_DIR) / "tests/bad_cases")) {
        const std::string name = e.path().filename().string();
        if (name.rfind("dem_", 0) != 0 || e.path().extension() != ".toml") continue;
        std::ifstream f(e.path());
        std::string first;
        std::getline(f, first);
        ASSERT_EQ(first.rfind("# expect: ", 0), 0u) << name;
        const std::string expect = first.substr(10);
        try {
            auto c = config::Case::load(e.path().string());
            dem::setup_from_case(c);
            ADD_FAILURE() << name << ": accepted";
        } catch (const InputError& err) {
            EXPECT_NE(std::string(err.what()).find(expect), std::string::npos) << name << ": " << err.what();
        }
        ++n;
    }
    EXPECT_GE(n, 6);
}

TEST(DemCases, ShippedCasesSetUp) {
    for (auto& e : fs::directory_iterator(fs::path(BRIDGELB_SOURCE_DIR) / "cases/dem")) {
        if (e.path().extension() != ".toml") continue;
        auto c = config::Case::load(e.path().string());
        auto s = dem::setup_from_case(c);
        EXPECT_GT(s.system->particles().size(), 100u) << e.path();
        EXPECT_GT(s.end_time, 0) << e.path();
    }
}
