#include "engine/step_path.hpp"

#include "dembond/simulation.hpp"
#include "engine/fast_path.hpp"
#include "engine/reference_path.hpp"

namespace dembond {

std::unique_ptr<StepPath> make_step_path(const SimulationOptions& options) {
    if (options.reference) return std::make_unique<ReferencePath>();
    return std::make_unique<FastPath>(options.threads, options.simd);
}

bool SimulationOptions::simd_kernels_built() { return FastPath::simd_available(); }

}  // namespace dembond
