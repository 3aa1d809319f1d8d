// The measured quantities of one output row (docs/output-format.md): one place that knows
// every column's name and how to compute it, used by series.csv and by stage ends.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dembond/measure.hpp"
#include "dembond/simulation.hpp"

namespace dembond {

class SeriesSampler {
public:
    SeriesSampler(const World& world, std::vector<Region> regions, std::optional<std::pair<int, int>> probe);

    /// Numeric column names, in output order (without step, time, stage).
    const std::vector<std::string>& names() const { return names_; }
    /// The same names without a World: what a scenario's stage ends may refer to.
    static std::vector<std::string> column_names(const std::vector<Region>& regions, bool probe);
    /// Values of every column for the simulation's present state.
    std::vector<double> sample(const Simulation& sim) const;
    /// Index of a column, or -1.
    int index(const std::string& name) const;

private:
    std::vector<std::string> names_;
    std::vector<Region> regions_;
    std::optional<std::pair<int, int>> probe_;
    double probe_rest_ = 0.0;
};

}  // namespace dembond
