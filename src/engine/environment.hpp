// Environment hooks of the engine, read strictly: a value that is not understood is an error
// with a message, never a crash (DEMBOND_THREADS=100000 once aborted in the thread pool).
#pragma once

#include <optional>

namespace dembond {

/// The most evaluation threads a Simulation accepts (the CLI's --threads has the same cap).
inline constexpr int kMaxThreads = 256;

/// DEMBOND_THREADS: unset or empty gives nothing; an integer in [1, kMaxThreads] gives that
/// count; anything else throws std::invalid_argument naming the variable and the range.
std::optional<int> threads_from_environment();

}  // namespace dembond
