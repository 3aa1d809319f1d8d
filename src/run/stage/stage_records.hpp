// What the stage loop (src/run/stage/runner.cpp, Run) keeps beside the simulation: a stage's stop
// conditions over the sampled columns (StopWatch), and the laboratory test's curves over its
// loading stage (LabRecorder). Both are saved in and restored from the run's checkpoint.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dembond/checkpoint.hpp"
#include "dembond/lab.hpp"
#include "dembond/measure.hpp"
#include "dembond/scenario.hpp"
#include "dembond/series.hpp"
#include "dembond/world.hpp"

namespace dembond::run_detail {

/// A stage's stop conditions (StageEnd::conditions) over the sampled columns: the values
/// at the stage's start (for relative crossings) and each crossing's peak so far.
class StopWatch {
public:
    StopWatch(const StageEnd& end, const SeriesSampler& sampler, const std::string& file, const StageSpec& st)
        : end_(end) {
        for (const StopCondition& c : end.conditions) {
            std::vector<int> cols;
            for (const Crossing& x : c.all) {
                cols.push_back(sampler.index(x.quantity));
                if (cols.back() < 0)
                    throw ScenarioError(file, st.line, fmt::format("stage.{}.until.quantity", st.name),
                                        fmt::format("no measured quantity \"{}\" (see docs/output-format.md)", x.quantity));
            }
            columns_.push_back(cols);
            peaks_.emplace_back(c.all.size(), -INFINITY);
        }
    }
    bool needs_samples() const { return !end_.conditions.empty(); }
    /// The columns the conditions read (SeriesSampler::sample's `only`).
    std::vector<int> columns() const {
        std::vector<int> all;
        for (const auto& c : columns_) all.insert(all.end(), c.begin(), c.end());
        return all;
    }
    void start(std::vector<double> values) { start_ = std::move(values); }
    void save(CheckpointWriter& out) const { out.put(start_), out.put(peaks_); }
    void load(CheckpointReader& in) { in.get(start_), in.get(peaks_); }

    /// The reason the stage ends now ("p above 1e+05 and ev above 0.01"), or empty.
    std::string check(const std::vector<double>& now) {
        for (std::size_t c = 0; c < end_.conditions.size(); ++c) {
            const std::vector<Crossing>& all = end_.conditions[c].all;
            bool holds = true;
            std::string reason;
            for (std::size_t k = 0; k < all.size(); ++k) {  // every peak is kept up to date
                const Crossing& x = all[k];
                const int col = columns_[c][k];
                const double v = now[col] - (x.relative ? start_[col] : 0.0);
                double& peak = peaks_[c][k];
                peak = std::max(peak, v);
                bool met = false;
                std::string what;
                switch (x.test) {
                    case Crossing::Test::above: met = v >= x.value; what = " above " + format_number(x.value); break;
                    case Crossing::Test::below: met = v <= x.value; what = " below " + format_number(x.value); break;
                    case Crossing::Test::below_fraction_of_peak:
                        met = peak > 0.0 && peak > x.min_peak && v <= x.value * peak;
                        what = fmt::format(" below {} of its peak {}", format_number(x.value), format_number(peak));
                        break;
                }
                holds = holds && met;
                reason += (k ? " and " : "") + x.quantity + (x.relative ? " (change in stage)" : "") + what;
            }
            if (holds) return reason;
        }
        return {};
    }

private:
    const StageEnd& end_;
    std::vector<std::vector<int>> columns_;
    std::vector<std::vector<double>> peaks_;
    std::vector<double> start_;
};

/// The laboratory test's curves over its loading stage, and their properties
/// (include/dembond/lab.hpp): what properties.json holds.
class LabRecorder {
public:
    LabRecorder(const LabSpec& lab, const SeriesSampler& sampler, double flats) : lab_(lab), flats_(flats) {
        if (lab.test == LabSpec::Test::none) return;
        std::vector<const char*> names = {"axial_strain", "lateral_strain", "axial_stress", "lateral_stress", "deviator",
                                          "bonds_broken"};
        if (lab.test == LabSpec::Test::ucs || lab.test == LabSpec::Test::direct_tension) names.push_back("axial_strain_platen");
        if (lab.test == LabSpec::Test::brazilian) names = {"platen_force", "platen_displacement"};
        for (const char* name : names) columns_.push_back(sampler.index(name));
    }
    void start(const StageSpec& loading, const SeriesSampler& sampler, const World& w) {
        // the specimen as loading begins: how dense and how cemented it is
        double solid = 0.0;
        for (double r : w.disks.radius) solid += std::numbers::pi * r * r;
        sample_ = {{"disks", w.disks.size()}, {"bonds", w.bonds.size()},
                   {"bonds_per_disk", w.disks.size() ? 2.0 * double(w.bonds.size()) / double(w.disks.size()) : 0.0},
                   {"solid_fraction", solid / specimen_area(sampler, w)}};
        // biaxial: the confining stress is the target of the loading stage's lateral servo
        const StrainControl& xx = loading.controls.cell.xx;
        if (xx.mode == StrainControl::Mode::stress) confining_ = -xx.stress, servo_ = true;
        diameter_ = sampler.loading_width();
        // brazilian: the centre between the platens, where the split should start
        if (lab_.test == LabSpec::Test::brazilian)
            for (const Wall& wall : w.walls)
                if (wall.name == lab_.top || wall.name == lab_.bottom) centre_ += 0.5 * wall.point.y;
        started_ = true;
    }
    /// The specimen's area: the cell (biaxial), the platens' separation times the width (ucs),
    /// the disk of the measured diameter (brazilian, flats neglected).
    double specimen_area(const SeriesSampler& sampler, const World& w) const {
        switch (lab_.test) {
            case LabSpec::Test::ucs:
            case LabSpec::Test::direct_tension: return sampler.loading_width() * sampler.loading_separation();
            case LabSpec::Test::brazilian: return 0.25 * std::numbers::pi * sampler.loading_width() * sampler.loading_width();
            default: return measurement_volume(w);
        }
    }

    void save(CheckpointWriter& out) const {
        out.put(rows_), out.put(steps_), out.put(confining_), out.put(diameter_), out.put(centre_), out.put(started_), out.put(servo_);
        out.put(break_steps_), out.put(break_heights_), out.put(sample_.dump());
    }
    void load(CheckpointReader& in) {
        in.get(rows_), in.get(steps_), in.get(confining_), in.get(diameter_), in.get(centre_), in.get(started_), in.get(servo_);
        in.get(break_steps_), in.get(break_heights_);
        sample_ = nlohmann::json::parse(in.get<std::string>());
    }
    void add(std::int64_t step, const std::vector<double>& values) {
        rows_.emplace_back();
        steps_.push_back(step);
        for (int c : columns_) rows_.back().push_back(values[c]);
    }
    /// Bonds broken while loading: where a Brazilian split started.
    void add_breaks(const std::vector<BreakRecord>& breaks) {
        if (lab_.test != LabSpec::Test::brazilian) return;
        for (const BreakRecord& b : breaks) break_steps_.push_back(b.step), break_heights_.push_back(b.position.y);
    }

    nlohmann::json properties() const {
        nlohmann::json j = {{"test", lab_test_name(lab_.test)}, {"loading_stage", lab_.loading_stage},
                            {"rows", rows_.size()}, {"specimen_at_loading", sample_}};
        if (!started_) throw std::runtime_error(fmt::format("lab: the loading stage \"{}\" did not run", lab_.loading_stage));
        auto column = [&](std::size_t c) {
            std::vector<double> v;
            for (const auto& r : rows_) v.push_back(r[c]);
            return v;
        };
        auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
        if (lab_.test == LabSpec::Test::brazilian) {
            const std::vector<double> force = column(0);
            const lab::BrazilianProperties p = lab::brazilian_properties(force, column(1), diameter_, flats_);
            // where the split started: the first tenth of the breaks up to the peak's row (at
            // least the first few of loading)
            const auto peak = static_cast<std::size_t>(std::max_element(force.begin(), force.end()) - force.begin());
            std::size_t before_peak = 0;
            while (before_peak < break_steps_.size() && break_steps_[before_peak] <= steps_[peak]) ++before_peak;
            const std::size_t first = std::min(break_steps_.size(), std::max(lab::kMinBreaks, before_peak / 10));
            const std::vector<double> heights(break_heights_.begin(), break_heights_.begin() + static_cast<std::ptrdiff_t>(first));
            const lab::SplitOrigin split = lab::split_origin(heights, centre_, diameter_);
            j.update({{"tensile_strength", p.tensile_strength}, {"tensile_strength_line_load", p.tensile_strength / p.flat_correction},
                      {"flat_correction", p.flat_correction}, {"peak_force", p.peak_force}, {"diameter", p.diameter},
                      {"platen_displacement_at_peak", p.displacement_at_peak}, {"split_at_centre", split.at_centre},
                      {"split_median_offset", split.median_offset}, {"split_breaks_judged", split.breaks}});
            return j;
        }
        lab::SpecimenCurve curve{column(0), column(1), column(2), column(3), column(4), column(5), {}};
        if (lab_.test == LabSpec::Test::ucs || lab_.test == LabSpec::Test::direct_tension) curve.machine_strain = column(6);
        lab::ReadingRules rules;
        rules.lateral_servo = servo_;
        rules.lateral_target = confining_;
        rules.residual_strain = lab_.residual_strain;
        const lab::CompressionProperties p = lab::compression_properties(curve, rules);
        j.update({{"E50", p.E50}, {"nu", p.nu}, {"axial_strain_at_peak", p.axial_strain_at_peak},
                  {"crack_initiation_stress", number(p.crack_initiation_stress)},
                  {"crack_damage_stress", number(p.crack_damage_stress)}, {"residual_strain", lab_.residual_strain}});
        if (lab_.test == LabSpec::Test::ucs) {
            j["ucs"] = p.peak_deviator;
            j["residual_stress"] = number(p.residual_deviator);
            j["E50_platen"] = p.E50_machine;
        } else if (lab_.test == LabSpec::Test::direct_tension) {
            // tension positive: the peak pull over the width, the moduli of the stretch
            j["tensile_strength"] = p.peak_deviator;
            j["residual_stress"] = number(p.residual_deviator);
            j["E50_platen"] = p.E50_machine;
            j.erase("crack_damage_stress");  // a volumetric reversal is a compression measure
        } else {
            j.update({{"confining_stress", confining_}, {"mean_confining_stress", p.mean_lateral_stress},
                      {"confining_stress_error", p.lateral_stress_error}, {"peak_deviator", p.peak_deviator},
                      {"residual_deviator", number(p.residual_deviator)}, {"dilatancy_angle_deg", p.dilatancy_angle_deg},
                      {"E50_platen", p.E50_machine}});
        }
        return j;
    }

private:
    const LabSpec& lab_;
    double flats_ = 0.0;                 ///< brazilian: the flats' width over the diameter (the crop's)
    std::vector<int> columns_;
    std::vector<std::vector<double>> rows_;
    std::vector<std::int64_t> steps_;    ///< the step of each row
    std::vector<std::int64_t> break_steps_;
    std::vector<double> break_heights_;  ///< brazilian: y of each bond broken while loading
    double confining_ = 0.0, diameter_ = 0.0, centre_ = 0.0;
    bool started_ = false, servo_ = false;
    nlohmann::json sample_;
};

}  // namespace dembond::run_detail
