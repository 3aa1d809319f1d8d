#include "engine/environment.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

namespace dembond {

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

}  // namespace dembond
