#pragma once
// `bridgelb run` and `bridgelb check`: load the case, set up, dispatch on simulation.mode.
#include <string>
#include <vector>

#include "bridgelb/app/run_coupled.hpp"
#include "bridgelb/app/run_options.hpp"
#include "bridgelb/config/case.hpp"

namespace bridgelb::app {
int run_case_file(const std::string& file, const std::vector<std::string>& overrides,
                  RunOptions opt);
/// `bridgelb run` of a loaded case (the output folder is created as for a file); a coupled
/// mode takes the caller's hooks (run_coupled.hpp): the validations run their cases so.
int run_case(const config::Case& c, RunOptions opt, const CoupledHooks& hooks = {});
int check_case_file(const std::string& file, const std::vector<std::string>& overrides);
}  // namespace bridgelb::app
