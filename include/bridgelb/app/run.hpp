#pragma once
// `bridgelb run` and `bridgelb check`: load the case, set up, dispatch on simulation.mode.
#include <string>
#include <vector>

#include "bridgelb/app/run_options.hpp"

namespace bridgelb::app {
int run_case_file(const std::string& file, const std::vector<std::string>& overrides, RunOptions opt);
int check_case_file(const std::string& file, const std::vector<std::string>& overrides);
}  // namespace bridgelb::app
