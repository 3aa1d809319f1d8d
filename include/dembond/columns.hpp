// The columns of series.csv (docs/output-format.md) as one table: each column's name, unit and
// how it is computed. The names are known from a scenario alone (what a stage end or [output]
// columns may name is checked when the file is read); SeriesSampler (series.hpp) evaluates the
// same table on a simulation.
#pragma once

#include <functional>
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

/// What a column's value is computed from: one simulation state (defined in series.cpp).
class SeriesRow;

struct SeriesColumn {
    std::string name;
    std::string unit;  ///< SI, per metre of depth for forces and energies; "-" for a number
    std::function<double(const SeriesRow&)> compute;
};

/// The columns of a run, in output order (without step, time, stage).
std::vector<SeriesColumn> series_columns(const ColumnSet& set);

/// The names of series_columns(set), in order.
std::vector<std::string> series_column_names(const ColumnSet& set);

/// The walls of a scenario's World in order: the deposition box's (floor, left, right),
/// then the [[wall]]s.
std::vector<std::string> scenario_wall_names(const PackingSpec& packing, const std::vector<WallSpec>& walls);

}  // namespace dembond
