#pragma once
// The coupled validations run the production loop (app/run_coupled.hpp) on a case written as
// TOML text: run_coupled_case_text parses it, runs it through app::run_case with the caller's
// hooks (grains placed before step 1, measurements after each step) into a temporary output
// folder (removed afterwards; kept under validation::output_dir()/<tag> when that is set), and
// returns the run's JSON summary. A RunError of the loop (a diverging run) propagates.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "bridgelb/app/run.hpp"
#include "bridgelb/config/case.hpp"
#include "bridgelb/validation/registry.hpp"

namespace bridgelb::validation {

inline nlohmann::json run_coupled_case_text(const std::string& tag, const std::string& toml,
                                            const app::CoupledHooks& hooks = {}) {
    namespace fs = std::filesystem;
    const std::string keep = output_dir();
    const fs::path dir =
        keep.empty() ? fs::temp_directory_path() / fmt::format("bridgelb-{}-{}", tag, ::getpid())
                     : fs::path(keep) / tag;
    struct Cleanup {
        fs::path p;
        bool remove;
        ~Cleanup() {
            std::error_code ec;
            if (remove) fs::remove_all(p, ec);
        }
    } cleanup{dir, keep.empty()};
    const auto c = config::Case::parse(toml, tag + ".toml");
    app::RunOptions opt;
    opt.out_dir = dir.string();
    opt.progress = false;
    opt.verbose = false;
    nlohmann::json summary;
    app::CoupledHooks h = hooks;
    h.summary = &summary;
    app::run_case(c, opt, h);
    return summary;
}

}  // namespace bridgelb::validation
