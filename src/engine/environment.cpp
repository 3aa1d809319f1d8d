// The environment hooks of the engine, read here and nowhere else (SimulationOptions::from_environment),
// strictly: a value that is not understood is an error with a message, never a crash
// (DEMBOND_THREADS=100000 once aborted in the thread pool).
#include <fmt/format.h>

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

#include "dembond/simulation.hpp"
#include "engine/environment.hpp"

namespace dembond {

namespace {

/// DEMBOND_THREADS: unset or empty gives nothing; an integer in [1, kMaxThreads] gives that
/// count; anything else throws std::invalid_argument naming the variable and the range.
std::optional<int> threads_from_environment() {
    const char* e = std::getenv("DEMBOND_THREADS");
    if (!e || !*e) return std::nullopt;
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(e, &end, 10);
    if (errno != 0 || end == e || *end != '\0' || v < 1 || v > kMaxThreads)
        throw std::invalid_argument(
            fmt::format("DEMBOND_THREADS={}: expected an integer in [1, {}] (evaluation threads)", e, kMaxThreads));
    return static_cast<int>(v);
}

}  // namespace

SimulationOptions SimulationOptions::from_environment(SimulationOptions base) {
    if (const char* e = std::getenv("DEMBOND_REFERENCE_PATH"); e && *e == '1') base.reference = true;
    if (const auto t = threads_from_environment()) base.threads = *t;
    if (const char* e = std::getenv("DEMBOND_SIMD"); e && *e == '0') base.simd = false;
    return base;
}

SimulationOptions SimulationOptions::from_environment() { return from_environment(SimulationOptions{}); }

}  // namespace dembond
