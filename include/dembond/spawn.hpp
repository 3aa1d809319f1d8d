// Starting a helper program without a shell: the arguments go to it as they are, so any
// path works and none is interpreted (`dembond paper --out "x'; touch y; echo '"` once ran
// the touch through std::system).
#pragma once

#include <string>
#include <vector>

namespace dembond {

/// Runs argv[0] (searched in PATH if it has no '/') with the arguments argv, waits for it, and
/// returns its exit status; 128 + N if signal N ended it. Throws std::runtime_error if it
/// cannot be started.
int run_program(const std::vector<std::string>& argv);

/// The Python of the reports: Debian's /usr/bin/python3 (the one that sees python3-matplotlib)
/// if present, else python3 from PATH.
std::string python_program();

}  // namespace dembond
