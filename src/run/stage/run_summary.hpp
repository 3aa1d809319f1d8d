// summary.json's "parameters": what the scenario asked for, the laws' keys from their
// declarations (include/dembond/parameters.hpp).
#pragma once

#include <nlohmann/json.hpp>

#include "dembond/scenario.hpp"

namespace dembond::run_detail {

/// The seed, the packing, the disks' and the bonds' parameters (ParameterSpec::in_summary) and
/// the overrides of scenario `s`.
nlohmann::json scenario_parameters(const Scenario& s);

}  // namespace dembond::run_detail
