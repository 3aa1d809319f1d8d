// `dembond lab`: the laboratory's tests run as one suite on one cement (docs/lab.md §6):
// every test on every seed, each on a sample prepared for that seed, then the material card
// (include/dembond/lab_card.hpp). This is the plan of its runs; the CLI runs them
// (run_batch) and writes the report.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dembond/batch.hpp"
#include "dembond/scenario.hpp"

namespace dembond {

struct LabSuiteOptions {
    std::vector<std::filesystem::path> tests;  ///< the tests' scenario files
    /// A material card: its [packing], [material] and [bonding] replace the tests' own, key by
    /// key (cut specimens take [packing] for the sample they are cut from). Empty: none.
    std::filesystem::path material;
    std::vector<int> seeds;                    ///< empty: each test's [lab] seeds, else its seed
    std::filesystem::path prepare;             ///< the sample preparation scenario (prepare.toml)
    /// `--set` overrides after the card's (a calibration's parameters): of the [packing],
    /// [material] and [bonding] keys, each goes where the card's keys of its table go.
    std::vector<std::string> overrides;
};

class LabSuite {
public:
    /// Reads every test with its overrides; throws ScenarioError for a bad test or card.
    LabSuite(LabSuiteOptions options, std::filesystem::path out);

    /// First: the samples the cut specimens are cut from, one per seed and shape, into
    /// OUT/samples/SHAPE-seedN (prepare.toml at the stored sample's aspect).
    std::vector<BatchCase> sample_cases() const;
    /// Then: each test on each seed into OUT/seed-N/NAME; a test that reads a packing file
    /// reads its seed's sample instead, cut with the stored test's margins (or whole, in its
    /// periodic cell). Throws std::runtime_error when a sample is missing (its preparation
    /// failed).
    std::vector<BatchCase> test_cases() const;
    /// After the tests: OUT/lab.json (the material card, with the files and keys used).
    nlohmann::json write_card() const;

    const std::vector<int>& seeds() const { return seeds_; }
    /// How many runs the suite makes: the samples, then every test on each of its seeds.
    std::size_t run_count() const;

    /// The [packing], [material] and [bonding] keys of a card as `--set` overrides (TOML
    /// values written inline), `tables` naming which of the three to take.
    static std::vector<std::string> card_overrides(const std::filesystem::path& card, const std::vector<std::string>& tables);

private:
    struct Test {
        std::filesystem::path file;
        Scenario scenario;                    ///< as read with the card's overrides
        std::vector<std::string> overrides;   ///< the card's
        /// a specimen cut from a prepared sample (or the whole of it, periodic): each seed
        /// prepares its own, of the stored sample's shape
        bool cut = false;
        double aspect = 1.0;                  ///< cut: the stored sample's cell width / height
        Vec2 stored_cell;                     ///< cut: that cell, m
    };
    std::string shape_name(double aspect) const;
    std::filesystem::path sample_dir(double aspect, int seed) const;
    std::vector<int> seeds_of(const Test& t) const;

    LabSuiteOptions options_;
    std::filesystem::path out_;
    std::vector<Test> tests_;
    std::vector<std::string> prepare_overrides_;
    std::vector<int> seeds_;                  ///< every seed of the suite, in order
};

}  // namespace dembond
