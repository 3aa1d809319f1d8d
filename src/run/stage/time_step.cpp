// The run's time step and its cementing stages' (include/dembond/run.hpp): the stable step,
// the scenario's time.dt checked against it, and the steps a run will take where it cements.
#include <fmt/format.h>

#include "dembond/generate.hpp"
#include "dembond/run.hpp"
#include "dembond/simulation.hpp"

namespace dembond {

double choose_time_step(const Scenario& s, double stable, const StageSpec* after_stage) {
    // a stable step of 0 s (or not finite) is the arithmetic's limit, not a short step: m / k
    // under- or overflowed (kn = 1e308, a radius or density of 1e-300), and `check` said ok
    // where every step then failed
    if (!(stable > 0.0) || !std::isfinite(stable))
        throw ScenarioError(s.path.string(), 0, "",
                            fmt::format("the stable time step is {:g} s: the disks' mass (material.density times the area "
                                        "of packing.radius) or their stiffest spring (material.kn, material.ks, the "
                                        "bonding springs) is beyond what double precision holds; give values in range",
                                        stable));
    if (!(s.dt > 0.0)) return stable;
    if (s.dt > stable && !s.dt_force) {  // named where time.dt is set (the scenario, or a file it extends)
        const std::string when =
            after_stage ? fmt::format(" once stage \"{}\" has made its bonds (line {})", after_stage->name, after_stage->line) : "";
        throw ScenarioError(s.dt_file.empty() ? s.path.string() : s.dt_file, s.dt_line, "time.dt",
                            fmt::format("{:g} s is above the stable time step {:g} s{} (safety {:g} times "
                                        "sqrt(m/k) of the stiffest spring); lower it, leave it out (0: the "
                                        "stable step, taken again after each cementing stage) or set time.force = true",
                                        s.dt, stable, when, s.dt_safety));
    }
    return s.dt;
}

Random cementing_random(const Scenario& s, std::size_t stage_index) {
    return Random(s.seed ^ (0xCE3E47ull * (stage_index + 1)));
}

std::vector<CementingStep> predict_cementing_steps(const Scenario& s, const World& world) {
    std::vector<CementingStep> steps;
    World w = world;
    for (std::size_t k = 0; k < s.stages.size(); ++k) {
        if (!s.stages[k].bond) continue;
        BondingSpec rule = s.bonding;
        rule.enabled = true;
        Random rng = cementing_random(s, k);
        CementingStep c{s.stages[k].name, bond_close_pairs(w, rule, rng), 0.0, 0.0};
        c.stable_dt = Simulation(World(w), SimulationOptions{}).stable_time_step(s.dt_safety);
        c.dt = choose_time_step(s, c.stable_dt, &s.stages[k]);
        steps.push_back(c);
    }
    return steps;
}

}  // namespace dembond
