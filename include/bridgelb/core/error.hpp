#pragma once
// Error kinds that map to the command line's exit codes: bad input → 2, a failed run → 1.
#include <stdexcept>
#include <string>

namespace bridgelb {

/// The user's input (case file, option, geometry) cannot be run. Exit code 2.
/// The message says which key or value, what is allowed, and what to change.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A run that started but could not go on (divergence, I/O failure mid-run). Exit code 1.
class RunError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace bridgelb
