// Reading the laws' keys of a scenario ([material], [bonding]) from their declarations
// (include/dembond/parameters.hpp, laws.hpp): one reader for every law's parameters.
#pragma once

#include "dembond/scenario.hpp"
#include "scenario/table_reader.hpp"

namespace dembond::scenario_detail {

/// [material]: the disks' keys, contact_model, every contact law's keys (each is read and
/// checked whichever the model), the shared ones and the rolling resistance's.
void read_material(TableReader& t, DiskMaterial& m);

/// [bonding]. `cement_later`: some stage has `bond = true`; the sample is then bonded at that
/// stage only, unless `enabled = true` asks for bonds at set-up as well.
void read_bonding(TableReader& t, BondingSpec& b, bool cement_later);

}  // namespace dembond::scenario_detail
