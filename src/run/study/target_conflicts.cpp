// Targets that cannot be met together (src/run/study/target_conflicts.hpp).
#include "run/study/target_conflicts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace dembond {

namespace {

struct Best {
    double error = INFINITY;  ///< the smallest |error| (alone) or max |error| of a pair
    int evaluation = 0;
};

/// The evaluations not dominated in (|e_a|, |e_b|) (no other is at least as close in both and
/// closer in one), by |e_a| rising.
nlohmann::json pareto_front(const std::vector<EvaluatedErrors>& evaluations, std::size_t a, std::size_t b,
                            const std::string& name_a, const std::string& name_b) {
    std::vector<const EvaluatedErrors*> measured;
    for (const EvaluatedErrors& e : evaluations)
        if (std::isfinite(e.relative[a]) && std::isfinite(e.relative[b])) measured.push_back(&e);
    std::sort(measured.begin(), measured.end(), [&](const EvaluatedErrors* x, const EvaluatedErrors* y) {
        const double xa = std::abs(x->relative[a]), ya = std::abs(y->relative[a]);
        return xa != ya ? xa < ya : std::abs(x->relative[b]) < std::abs(y->relative[b]);
    });
    nlohmann::json front = nlohmann::json::array();
    double lowest_b = INFINITY;  // sweeping by |e_a|: a point is on the front when its |e_b| is a new low
    for (const EvaluatedErrors* e : measured)
        if (std::abs(e->relative[b]) < lowest_b) {
            lowest_b = std::abs(e->relative[b]);
            front.push_back({{"evaluation", e->evaluation}, {name_a, e->relative[a]}, {name_b, e->relative[b]}});
        }
    return front;
}

}  // namespace

nlohmann::json target_conflicts(const std::vector<std::string>& names, double tolerance,
                                const std::vector<EvaluatedErrors>& evaluations, bool settled) {
    const std::size_t n = names.size();
    std::vector<Best> alone(n);
    for (const EvaluatedErrors& e : evaluations)
        for (std::size_t t = 0; t < n; ++t)
            if (std::isfinite(e.relative[t]) && std::abs(e.relative[t]) < alone[t].error)
                alone[t] = {std::abs(e.relative[t]), e.evaluation};
    nlohmann::json out = {{"tolerance", tolerance}, {"settled", settled}, {"targets", nlohmann::json::object()},
                          {"out_of_reach", nlohmann::json::array()}, {"pairs", nlohmann::json::array()}};
    std::vector<std::string> said;
    for (std::size_t t = 0; t < n; ++t) {
        const bool measured = std::isfinite(alone[t].error);
        out["targets"][names[t]] = {{"best_alone", measured ? nlohmann::json(alone[t].error) : nullptr},
                                    {"at_evaluation", alone[t].evaluation}, {"reached_alone", alone[t].error <= tolerance}};
        if (alone[t].error > tolerance) {
            out["out_of_reach"].push_back(names[t]);
            said.push_back(measured ? fmt::format("{} {} (at best {:.3g} % off, evaluation {})", names[t],
                                                  settled ? "is out of reach" : "was never within the tolerance",
                                                  100.0 * alone[t].error, alone[t].evaluation)
                                    : fmt::format("{} was never measured", names[t]));
        }
    }
    std::vector<std::pair<Best, nlohmann::json>> pairs;
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 1; b < n; ++b) {
            Best together;
            for (const EvaluatedErrors& e : evaluations) {
                const double worse = std::max(std::abs(e.relative[a]), std::abs(e.relative[b]));
                if (std::isfinite(worse) && worse < together.error) together = {worse, e.evaluation};
            }
            if (!std::isfinite(together.error) || together.error <= tolerance ||
                together.error <= std::max(alone[a].error, alone[b].error))
                continue;
            pairs.push_back({together, {{"targets", {names[a], names[b]}},
                                        {"best_together", together.error}, {"at_evaluation", together.evaluation},
                                        {"best_alone", {alone[a].error, alone[b].error}},
                                        {"pareto_front", pareto_front(evaluations, a, b, names[a], names[b])}}});
        }
    std::stable_sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) { return x.first.error > y.first.error; });
    for (const auto& [best, pair] : pairs) {
        out["pairs"].push_back(pair);
        const double ea = pair["best_alone"][0], eb = pair["best_alone"][1];
        said.push_back(fmt::format("{} and {} {}: alone they come within {:.3g} % and {:.3g} %, both at once only "
                                   "within {:.3g} % (evaluation {}; the trade-off: conflicts.pairs' pareto_front)",
                                   pair["targets"][0].get<std::string>(), pair["targets"][1].get<std::string>(),
                                   settled ? "conflict" : "were not met together", 100.0 * ea, 100.0 * eb, 100.0 * best.error,
                                   best.evaluation));
    }
    std::string summary;
    for (const std::string& s : said) summary += (summary.empty() ? "" : "; ") + s;
    if (summary.empty())
        summary = "no target is out of reach and no two fight over the evaluations made (three or more may, together)";
    else if (!settled)
        summary += "; the search stopped before it settled, so more evaluations may still meet them";
    out["summary"] = summary;
    return out;
}

}  // namespace dembond
