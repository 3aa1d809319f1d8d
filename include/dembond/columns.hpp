// The names of series.csv's numeric columns (docs/output-format.md), known from a scenario
// alone: what a stage end or [output] columns may name, checked when the file is read. The
// values come from SeriesSampler (series.hpp), which uses these same names.
#pragma once

#include <string>
#include <vector>

#include "dembond/scenario.hpp"

namespace dembond {

/// Which optional column groups a run has.
struct ColumnSet {
    std::vector<Region> regions;         ///< vx_NAME, vy_NAME
    bool probe = false;                  ///< the probed pair's displacement, force, ...
    std::vector<std::string> walls;      ///< wall_NAME_force_x, ..., in World order
    LabSpec::Test lab = LabSpec::Test::none;  ///< the laboratory test's columns
};

std::vector<std::string> series_column_names(const ColumnSet& set);

/// The walls of a scenario's World in order: the deposition box's (floor, left, right),
/// then the [[wall]]s.
std::vector<std::string> scenario_wall_names(const PackingSpec& packing, const std::vector<WallSpec>& walls);

}  // namespace dembond
