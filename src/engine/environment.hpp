// Limits shared by the engine and the command line.
#pragma once

namespace dembond {

/// The most evaluation threads a Simulation accepts (the CLI's --threads has the same cap;
/// SimulationOptions::from_environment checks DEMBOND_THREADS against it).
inline constexpr int kMaxThreads = 256;

}  // namespace dembond
