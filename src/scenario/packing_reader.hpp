// Reading a scenario's [packing]: the generator and its keys.
#pragma once

#include "dembond/scenario.hpp"
#include "scenario/table_reader.hpp"

namespace dembond::scenario_detail {

/// [packing]: the generator's keys (another generator's are refused), the crop, the packing
/// file; `bonded`: the scenario has a [bonding] table (for the estimate of the set-up's memory).
void read_packing(TableReader& t, Scenario& s, bool bonded);

}  // namespace dembond::scenario_detail
