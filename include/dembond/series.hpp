// The measured quantities of one output row (docs/output-format.md): one place that knows
// every column's name and how to compute it, used by series.csv and by stage ends.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dembond/columns.hpp"
#include "dembond/measure.hpp"
#include "dembond/simulation.hpp"

namespace dembond {

class SeriesSampler {
public:
    /// The columns of series_column_names (columns.hpp) for this world's regions, probe,
    /// walls and laboratory test. Throws ScenarioError for a lab platen that is not a wall.
    SeriesSampler(const World& world, std::vector<Region> regions, std::optional<std::pair<int, int>> probe,
                  LabSpec lab = {});

    /// Numeric column names, in output order (without step, time, stage).
    const std::vector<std::string>& names() const { return names_; }
    /// Values of every column for the simulation's present state. With `only` (column
    /// indices), the costly columns not in it (ke, e_contact, e_bond, clusters) are NaN: what
    /// a stop condition tested every step reads.
    std::vector<double> sample(const Simulation& sim, const std::vector<int>& only = {}) const;
    /// Index of a column, or -1.
    int index(const std::string& name) const;
    /// The laboratory columns' strains and platen displacement count from now (the start of
    /// the loading stage).
    void start_loading(const World& world);
    /// ucs, brazilian: the specimen's width across the middle of its height at the start of
    /// loading (a Brazilian disk's diameter), m.
    double loading_width() const { return width0_; }
    /// ucs, brazilian: the platens' separation at the start of loading, m.
    double loading_separation() const { return separation0_; }
    /// The references the columns count from, for a checkpoint.
    template <class Out>
    void save(Out& out) const { out.put(probe_rest_), out.put(strain0_), out.put(separation0_), out.put(width0_), out.put(deviation0_); }
    template <class In>
    void load(In& in) { in.get(probe_rest_), in.get(strain0_), in.get(separation0_), in.get(width0_), in.get(deviation0_); }

private:
    /// The laboratory specimen's measures: platen separation and specimen width, m.
    double platen_separation(const World& world) const;
    /// Across the middle half of the specimen's height: its width (outer disk surfaces) and
    /// the standard deviation of the disk centres' lateral coordinate, m.
    struct Spread {
        double width = 0.0, deviation = 0.0;
    };
    Spread specimen_spread(const World& world) const;
    /// Mean compressive normal force of the two platens on the specimen, N/m.
    double platen_force(const World& world) const;

    std::vector<std::string> names_;
    std::vector<Region> regions_;
    std::optional<std::pair<int, int>> probe_;
    double probe_rest_ = 0.0;
    LabSpec lab_;
    int top_ = -1, bottom_ = -1;                 ///< lab platens: indices into World::walls
    Mat2 strain0_;                               ///< cell strain at the start of loading
    double separation0_ = 0.0, width0_ = 0.0;    ///< platen separation and width at the start of loading
    double deviation0_ = 0.0;                    ///< the centres' lateral spread at the start of loading
};

}  // namespace dembond
