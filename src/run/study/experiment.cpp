#include "dembond/experiment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "dembond/batch.hpp"
#include "dembond/lab.hpp"
#include "dembond/output.hpp"
#include "dembond/trent_bond.hpp"
#include "run/study/json_file.hpp"
#include "output/json_text.hpp"
#include "dembond/output_dir.hpp"

namespace dembond {

namespace {

struct Table {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
};

Table read_csv(const std::filesystem::path& p) {
    Table t;
    std::ifstream in(p);
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
        if (first) t.header = cells;
        else t.rows.push_back(cells);
        first = false;
    }
    return t;
}

/// Eq. 1 tabulated: k_rel (exact ratio) and the linear law of eq. 2, per alpha and delta.
RunResult bond_stiffness_table(const Scenario& s, const RunOptions& o) {
    RunResult r;
    CsvWriter csv(o.out_dir / "series.csv", {"alpha", "delta", "beta_over_alpha", "k_rel", "k_rel_linear"});
    for (double alpha : s.experiment.alphas)
        for (double delta : s.experiment.deltas)
            for (int k = 0; k < s.experiment.points; ++k) {
                const double f = static_cast<double>(k) / (s.experiment.points - 1);
                const double beta = f * alpha;
                const double exact = trent::tension_integral(alpha, beta, delta) / trent::tension_integral(alpha, 0.0, delta);
                csv.row({format_number(alpha), format_number(delta), format_number(f), format_number(exact),
                         format_number(1.0 - f)});
            }
    return r;
}

/// A laboratory sweep's properties.json: each case's properties, and for biaxial tests at
/// several confining stresses the Mohr-Coulomb envelope of their peaks (and of their
/// residual strengths).
void lab_sweep_properties(const Scenario& base, const std::vector<std::filesystem::path>& dirs,
                          const std::vector<std::string>& labels, const std::filesystem::path& out, nlohmann::json& summary) {
    nlohmann::json props = {{"test", lab_test_name(base.lab.test)},
                            {"tests", nlohmann::json::array()}};
    std::vector<double> s3, s1_peak, s3_residual, s1_residual;
    for (std::size_t k = 0; k < dirs.size(); ++k) {
        nlohmann::json p = read_json_or_empty(dirs[k] / "properties.json");
        p["label"] = labels[k];
        props["tests"].push_back(p);
        if (p.contains("confining_stress") && p.contains("peak_deviator")) {
            const double c = p["confining_stress"].get<double>();
            s3.push_back(c);
            s1_peak.push_back(c + p["peak_deviator"].get<double>());
            // a test stopped before the residual strain has none (null)
            if (p.contains("residual_deviator") && p["residual_deviator"].is_number())
                s3_residual.push_back(c), s1_residual.push_back(c + p["residual_deviator"].get<double>());
        }
    }
    if (base.lab.test == LabSpec::Test::biaxial) {
        try {
            const lab::MohrCoulomb peak = lab::fit_mohr_coulomb(s3, s1_peak);
            props.update({{"cohesion", peak.cohesion}, {"friction_angle_deg", peak.friction_angle_deg},
                          {"fit_residual", peak.residual}, {"envelope_ucs", lab::envelope_ucs(peak)}});
            try {
                const lab::HoekBrown hb = lab::fit_hoek_brown(s3, s1_peak);
                props["hoek_brown"] = {{"ucs", hb.ucs}, {"mi", hb.mi}, {"fit_residual", hb.residual}};
            } catch (const std::exception& e) {
                props["hoek_brown"] = {{"error", e.what()}};
            }
            const lab::MohrCoulomb residual = lab::fit_mohr_coulomb(s3_residual, s1_residual);
            props["residual_envelope"] = {{"cohesion", residual.cohesion}, {"friction_angle_deg", residual.friction_angle_deg},
                                          {"fit_residual", residual.residual}};
        } catch (const std::exception& e) {
            props["fit_error"] = e.what();
        }
    }
    write_file_atomically(out / "properties.json", json_text(props));
    summary["properties"] = props;
}

/// A sweep: the scenario run once per value into sub-folders, then joined into series.csv.
RunResult sweep(const Scenario& base, const std::vector<std::string>& overrides, const RunOptions& o,
                nlohmann::json& summary) {
    RunResult total;
    std::vector<std::filesystem::path> dirs;
    std::vector<std::string> labels;
    const ExperimentSpec& e = base.experiment;
    const std::vector<ExperimentSweepCase> cases = experiment_sweep_cases(base, overrides);
    for (std::size_t k = 0; k < cases.size(); ++k) {
        const std::string& label = cases[k].label;
        const double v = cases[k].value;
        const std::vector<std::string>& ov = cases[k].overrides;
        const auto dir = o.out_dir / label;
        RunOptions sub = o;
        sub.out_dir = dir;
        Scenario sc = load_scenario(base.path, ov);
        sc.experiment.kind = ExperimentSpec::Kind::run;
        const RunResult r = run_scenario(sc, sub);
        if (r.status != "ok") {
            total.status = r.status;
            total.error = fmt::format("{} = {}: {}", e.sweep_column.empty() ? e.sweep_key : e.sweep_column, label, r.error);
            return total;
        }
        const nlohmann::json run = read_json_or_empty(dir / "summary.json");
        if (k == 0 && run.contains("quasi_static_peak_force")) summary["quasi_static_peak_force"] = run["quasi_static_peak_force"];
        dirs.push_back(dir);
        labels.push_back(label);
        summary["runs"].push_back({{"label", label}, {"value", v}, {"folder", label},
                                   {"final", run.value("final", nlohmann::json::object())}});
    }
    if (base.lab.test != LabSpec::Test::none) lab_sweep_properties(base, dirs, labels, o.out_dir, summary);
    // join the runs' series
    if (e.join == ExperimentSpec::Join::stack) {
        std::unique_ptr<CsvWriter> out;
        for (std::size_t k = 0; k < dirs.size(); ++k) {
            const Table t = read_csv(dirs[k] / "series.csv");
            if (!out) {
                std::vector<std::string> header{e.sweep_column.empty() ? "value" : e.sweep_column};
                header.insert(header.end(), t.header.begin(), t.header.end());
                out = std::make_unique<CsvWriter>(o.out_dir / "series.csv", header);
            }
            for (const auto& row : t.rows) {
                std::vector<std::string> cells{format_number(e.sweep_values[k])};
                cells.insert(cells.end(), row.begin(), row.end());
                out->row(cells);
            }
        }
    } else {
        std::vector<std::string> header{e.join_key};
        std::vector<Table> tables;
        std::vector<std::vector<int>> cols;
        for (std::size_t k = 0; k < dirs.size(); ++k) {
            tables.push_back(read_csv(dirs[k] / "series.csv"));
            std::vector<int> c;
            for (const auto& name : e.join_columns) {
                const auto it = std::find(tables.back().header.begin(), tables.back().header.end(), name);
                if (it == tables.back().header.end())
                    throw std::runtime_error(fmt::format("sweep: run {} has no column {}", labels[k], name));
                c.push_back(static_cast<int>(it - tables.back().header.begin()));
                header.push_back(name + "_" + labels[k]);
            }
            cols.push_back(c);
        }
        const auto key_col = std::find(tables[0].header.begin(), tables[0].header.end(), e.join_key) - tables[0].header.begin();
        CsvWriter out(o.out_dir / "series.csv", header);
        std::size_t rows = tables[0].rows.size();
        for (const auto& t : tables) rows = std::min(rows, t.rows.size());
        for (std::size_t r = 0; r < rows; ++r) {
            std::vector<std::string> cells{tables[0].rows[r][key_col]};
            for (std::size_t k = 0; k < tables.size(); ++k)
                for (int c : cols[k]) cells.push_back(tables[k].rows[r][c]);
            out.row(cells);
        }
    }
    return total;
}

}  // namespace

std::vector<ExperimentSweepCase> experiment_sweep_cases(const Scenario& base, const std::vector<std::string>& overrides) {
    const ExperimentSpec& e = base.experiment;
    std::vector<ExperimentSweepCase> cases;
    // the scales are the Trent bond's keys (bonding.crack_speed, bonding.E, bonding.T: the reader's
    // choices), read through its declaration
    const TrentCement base_cement = law_or_defaults<TrentCement>(base.bonding.material);
    constexpr std::string_view prefix = "bonding.";
    const ParameterSpec<TrentCement>* scale =
        e.sweep_scale.starts_with(prefix)
            ? find_parameter(TrentCement::parameters(), std::string_view(e.sweep_scale).substr(prefix.size()))
            : nullptr;
    for (std::size_t k = 0; k < e.sweep_values.size(); ++k) {
        const double v = e.sweep_values[k];
        ExperimentSweepCase c{e.sweep_labels.empty() ? format_number(v) : e.sweep_labels[k], v, overrides};
        double value = v;
        if (scale && scale->number) value *= base_cement.*scale->number;
        // "key=TEMPLATE": the value replaces {} in the template (e.g. a vector component)
        std::vector<std::string> keys{e.sweep_key};
        keys.insert(keys.end(), e.sweep_more_keys.begin(), e.sweep_more_keys.end());
        for (std::string key : keys) {
            std::string text = format_number(value);
            if (const auto eq = key.find('='); eq != std::string::npos) {
                std::string tmpl = key.substr(eq + 1);
                key = key.substr(0, eq);
                if (const auto brace = tmpl.find("{}"); brace != std::string::npos) tmpl.replace(brace, 2, text);
                text = tmpl;
            }
            c.overrides.push_back(key + "=" + text);
        }
        cases.push_back(std::move(c));
    }
    return cases;
}

RunResult run_experiment(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                         const RunOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    nlohmann::json summary;
    std::optional<OutputDirLock> lock;  // held until the experiment's summary is written
    summary["name"] = file.stem().string();
    summary["scenario"] = std::filesystem::absolute(file).string();
    RunResult r;
    try {  // a folder in use is left alone: no summary.json is written into it
        check_output_dir(o.out_dir);
        lock.emplace(o.out_dir);
        clear_previous_outputs(o.out_dir, "");
    } catch (const std::exception& e) {
        r.status = "failed";
        r.error = e.what();
        r.folder_refused = true;
        return r;
    }
    try {
        std::filesystem::copy_file(file, o.out_dir / file.filename(), std::filesystem::copy_options::overwrite_existing);
        const Scenario s = load_scenario(file, overrides);
        summary["title"] = s.experiment.title;
        summary["figure"] = s.experiment.figure;
        switch (s.experiment.kind) {
            case ExperimentSpec::Kind::run: {
                r = run_scenario(s, o);
                nlohmann::json run = read_json_or_empty(o.out_dir / "summary.json");
                run["title"] = s.experiment.title;
                run["figure"] = s.experiment.figure;
                write_file_atomically(o.out_dir / "summary.json", json_text(run));
                return r;
            }
            case ExperimentSpec::Kind::bond_stiffness: r = bond_stiffness_table(s, o); break;
            case ExperimentSpec::Kind::sweep:
                summary["runs"] = nlohmann::json::array();
                summary["sweep"] = {{"key", s.experiment.sweep_key}, {"column", s.experiment.sweep_column},
                                    {"values", s.experiment.sweep_values}, {"labels", s.experiment.sweep_labels}};
                r = sweep(s, overrides, o, summary);
                break;
        }
    } catch (const std::exception& e) {
        r.status = "failed";
        r.error = e.what();
    }
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary["status"] = r.status;
    summary["error"] = r.error;
    summary["wall_seconds"] = r.wall_seconds;
    try {
        write_file_atomically(o.out_dir / "summary.json", json_text(summary));
    } catch (const std::exception& e) {  // in a `dembond paper` worker thread an escape would abort
        r.error = r.status == "failed" ? r.error + "; then " + e.what() : std::string(e.what());
        r.status = "failed";
    }
    return r;
}

std::vector<std::filesystem::path> paper_experiments(const std::filesystem::path& source_dir) {
    // the paper's order; files not listed here follow in name order
    return experiment_files(source_dir / "experiments" / "paper",
                            {"bond-stiffness", "bond-rate", "bond-cycle", "compaction", "compaction-cemented", "shear-nc", "shear-oc",
                             "shear-nc-unbonded", "shear-oc-unbonded", "wave-soft", "wave-stiff", "wave-soft-stress", "wave-stiff-stress",
                             "wave-soft-poly", "wave-stiff-poly", "wave-breakable"});
}

}  // namespace dembond
