// Which calibration targets cannot be met together, read from the evaluations a search made
// (docs/calibration.md, "Targets that conflict"): a target out of reach on its own, and pairs
// of targets that fight (each alone comes closer than both at once), with the Pareto front of
// each such pair over the evaluations, the trade-off a user then chooses from.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dembond {

/// One evaluation's signed relative error per target, (achieved - target) / |target|; NaN
/// where it was not measured (a run failed, a property was missing).
struct EvaluatedErrors {
    int evaluation = 0;
    std::vector<double> relative;
};

/// For `names` (the targets, in the order of `relative`) and the tolerance of the search:
/// `targets` (per target: its best |error| alone and where), `out_of_reach` (targets never
/// within the tolerance), `pairs` (the pairs that fight, the worst first: their best
/// max(|e_a|, |e_b|), where, and the Pareto front in (|e_a|, |e_b|), by |e_a|), `summary`.
/// A pair fights when at no evaluation both are within the tolerance and their best together
/// is worse than each one's best alone. `settled`: the search ended on its own (the optimiser
/// converged) rather than at the budget or an interrupt; only then does the summary call them
/// a conflict, else it says they were not met together in the evaluations made, since more
/// evaluations might still meet them.
nlohmann::json target_conflicts(const std::vector<std::string>& names, double tolerance,
                                const std::vector<EvaluatedErrors>& evaluations, bool settled);

}  // namespace dembond
