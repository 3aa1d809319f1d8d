// The periodic cell's stress servo (docs/model.md §11): a loose random packing compacted by the
// pressure servo reaches and holds the target mean stress; pure shear at constant mean
// stress (rate_xx = -rate_yy plus the pressure servo) keeps p while the deviatoric strain
// grows exactly as prescribed. tests/data/servo.toml holds the scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "dembond/generate.hpp"
#include "dembond/series.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

struct StageTrace {
    std::vector<double> p, tau;
};

StageTrace run_stage(Simulation& sim, const StageSpec& stage) {
    sim.set_controls(stage.controls);
    StageTrace t;
    for (std::int64_t s = 0; s < *stage.end.steps; ++s) {
        sim.step();
        const Mat2 st = sim.average_stress();
        const double s12 = 0.5 * (st.xy + st.yx);
        t.p.push_back(-0.5 * st.trace());
        t.tau.push_back(std::sqrt(0.25 * (st.xx - st.yy) * (st.xx - st.yy) + s12 * s12));
    }
    return t;
}

double mean(const std::vector<double>& v, std::size_t from) {
    return std::accumulate(v.begin() + static_cast<std::ptrdiff_t>(from), v.end(), 0.0) /
           static_cast<double>(v.size() - from);
}
double max_deviation(const std::vector<double>& v, std::size_t from, double target) {
    double d = 0.0;
    for (std::size_t k = from; k < v.size(); ++k) d = std::max(d, std::abs(v[k] - target));
    return d;
}

TEST(Servo, CompactsToAndHoldsTheTargetMeanStressThenShearsAtConstantP) {
    const Scenario sc = load_scenario(testing::data_file("servo.toml"));
    ASSERT_EQ(sc.stages.size(), 3u);
    const double target = *sc.stages[0].controls.cell.pressure;
    Simulation sim(build_world(sc), SimulationOptions::from_environment());
    World& w = sim.world();
    w.dt = sim.stable_time_step(sc.dt_safety);
    const double area0 = w.cell.area();

    // compaction: from a solid fraction of 0.5 (no contacts, p = 0) the servo compresses at
    // its cap until the packing jams, then closes on the target
    const StageTrace compact = run_stage(sim, sc.stages[0]);
    std::size_t reached = compact.p.size();
    for (std::size_t k = 0; k < compact.p.size(); ++k)
        if (compact.p[k] >= 0.95 * target) { reached = k; break; }
    ASSERT_LT(reached, compact.p.size()) << "the servo never reached 95 % of the target";
    double solid = 0.0;
    for (double r : w.disks.radius) solid += testing::kPi * r * r;
    const double fraction = solid / w.cell.area();

    // hold: the mean stress stays at the target
    const StageTrace hold = run_stage(sim, sc.stages[1]);
    const double hold_mean = mean(hold.p, 0), hold_dev = max_deviation(hold.p, 0, target);

    // pure shear at constant mean stress
    const Mat2 e0 = w.strain;
    const StageTrace shear = run_stage(sim, sc.stages[2]);
    const std::size_t settle = 1000;  // the rearrangements that start the shear
    const double shear_mean = mean(shear.p, settle), shear_dev = max_deviation(shear.p, settle, target);
    const Mat2 de = w.strain - e0;
    const double t_shear = static_cast<double>(*sc.stages[2].end.steps) * w.dt;

    std::printf("[ measured ] servo: 95 %% of p = %.0f Pa at step %zu, solid fraction %.3f (area %.3f of start); "
                "hold: mean p error %.2e, max %.2e; shear: mean p error %.2e, max %.2e (after %zu steps), "
                "e11-e22 = %.4f, tau/p = %.3f\n",
                target, reached, fraction, w.cell.area() / area0, hold_mean / target - 1.0, hold_dev / target,
                shear_mean / target - 1.0, shear_dev / target, settle, de.xx - de.yy, shear.tau.back() / shear.p.back());

    // Tolerances: the servo relaxes in a few hundred steps against a stiffness that changes
    // with every contact made or lost, and the packing creeps under local damping; the
    // integral removes the offset the creep and the shear's dilatancy would leave. Hold: the
    // mean within 0.1 %, every step within 1 % (measured: 1e-7 and 8e-5). Shear: the mean
    // within 0.5 %, every step within 2 % (measured: 3e-5 and 0.6 %; the proportional servo
    // alone gave up to 2 % and 5 %).
    EXPECT_GT(fraction, 0.75) << "a jammed packing of disks is denser than 0.75";
    EXPECT_NEAR(hold_mean, target, 0.001 * target);
    EXPECT_LT(hold_dev, 0.01 * target);
    EXPECT_NEAR(shear_mean, target, 0.005 * target);
    EXPECT_LT(shear_dev, 0.02 * target);
    // the prescribed deviatoric rates: e11 - e22 = (0.5 - (-0.5)) t, independent of the
    // servo's isotropic part, which adds the same to both
    EXPECT_NEAR(de.xx - de.yy, 1.0 * t_shear, 1e-9);
    EXPECT_NEAR(de.xy, 0.0, 1e-15);
    // shearing mobilised a deviatoric stress
    EXPECT_GT(shear.tau.back(), 0.05 * shear.p.back());
}

TEST(Servo, ComponentStressServoHoldsS11) {
    // After compaction to p = 1e5 Pa, a normal-stress servo on xx (stress_xx = -1.2e5 Pa,
    // compressive) while yy is compressed at a prescribed 0.2 /s (a biaxial test): s11 is
    // held at its target while s22 grows past it. A proportional servo alone lags while the
    // load ramps by (the xx rate it must supply) / g, measured 1 % at 0.2 /s and 3.5 % at
    // 0.5 /s; the integral removes that lag (measured: mean 2e-4, every step 0.15 %).
    const Scenario sc = load_scenario(testing::data_file("servo.toml"));
    Simulation sim(build_world(sc), SimulationOptions::from_environment());
    World& w = sim.world();
    w.dt = sim.stable_time_step(sc.dt_safety);
    run_stage(sim, sc.stages[0]);
    Controls c = sc.stages[1].controls;
    c.cell = CellControl{};
    c.cell.xx = {StrainControl::Mode::stress, 0.0, -1.2e5};
    c.cell.yy = {StrainControl::Mode::rate, -0.2, 0.0};
    c.cell.max_rate = 20.0;
    c.cell.servo_relax_steps = 50;
    sim.set_controls(c);
    std::vector<double> s11, s22;
    for (int s = 0; s < 8000; ++s) {
        sim.step();
        s11.push_back(sim.average_stress().xx);
        s22.push_back(sim.average_stress().yy);
    }
    const double m11 = mean(s11, 2000), dev = max_deviation(s11, 2000, -1.2e5);
    std::printf("[ measured ] s11 servo: mean s11 error %.2e, max %.2e; s22 %.0f Pa\n", m11 / -1.2e5 - 1.0, dev / 1.2e5,
                s22.back());
    // the targets with a margin: mean within 0.2 % (target 1 %), every step within 1 % (5 %)
    EXPECT_NEAR(m11, -1.2e5, 0.002 * 1.2e5);
    EXPECT_LT(dev, 0.01 * 1.2e5);
    EXPECT_LT(s22.back(), -1.3e5) << "yy was compressed past xx";
}

TEST(Servo, HoldsTheMeanStressThroughACollapseOfTheBonds) {
    // The compacted sample is cemented at 100 kPa (the bonding rule of a [[stage]] bond =
    // true), loaded to 200 kPa, where the bonds carry part of the load, and then every bond
    // breaks at once: the stress drops as the contact skeleton alone takes the load, and the
    // servo, its rate capped, closes on the target again. Within 2000 steps (10 N) p is back
    // within 5 % and stays there; the capped steps after the target was first reached are
    // the servo's report of the collapse.
    const Scenario sc = load_scenario(testing::data_file("servo.toml"));
    Simulation sim(build_world(sc), SimulationOptions::from_environment());
    World& w = sim.world();
    w.dt = sim.stable_time_step(sc.dt_safety);
    run_stage(sim, sc.stages[0]);
    BondingSpec rule;
    rule.enabled = true;
    rule.material.law = LinearBondSprings{.kn = 2e8, .ks = 1e8};  // kn twice the contact stiffness: the bonds carry most of the load
    rule.material.breakable = false;
    rule.gap_ratio = 0.1;
    Random rng(7);
    const std::size_t made = bond_close_pairs(w, rule, rng);
    ASSERT_GT(made, w.disks.size());
    sim.refresh_forces();
    w.dt = sim.stable_time_step(sc.dt_safety);
    const double target = 2e5;
    Controls c = sc.stages[1].controls;
    c.cell.pressure = target;
    c.cell.max_rate = 2.0;
    sim.set_controls(c);
    const StageTrace loaded = run_stage(sim, StageSpec{"load", c, {}, {}, StageEnd{{}, 6000, {}}});
    ASSERT_NEAR(loaded.p.back(), target, 0.01 * target);
    const double bond_share = -0.5 * sim.average_bond_stress().trace() / target;
    // the collapse: every bond gone in one step, the servo keeps running
    w.bonds.erase_flagged(std::vector<std::uint8_t>(w.bonds.size(), 1));
    sim.refresh_forces();
    std::vector<double> p;
    for (int s = 0; s < 6000; ++s) {
        sim.step();
        p.push_back(-0.5 * sim.average_stress().trace());
    }
    const double drop = *std::min_element(p.begin(), p.end());
    const std::size_t back = 2000;
    const double after_mean = mean(p, back), after_dev = max_deviation(p, back, target);
    std::int64_t capped = 0;
    for (const ServoReport& r : sim.servo_reports()) capped += r.capped_after_settle;
    std::printf("[ measured ] collapse: bonds carried %.0f %% of p; p fell to %.0f %% of the target; after %zu steps "
                "mean error %.2e, max %.2e; %lld steps at the cap after settling\n",
                100 * bond_share, 100 * drop / target, back, after_mean / target - 1.0, after_dev / target,
                static_cast<long long>(capped));
    EXPECT_GT(bond_share, 0.3) << "the bonds must carry a real share for this to be a collapse";
    EXPECT_LT(drop, 0.8 * target) << "the collapse is a real one";
    EXPECT_NEAR(after_mean, target, 0.01 * target);
    EXPECT_LT(after_dev, 0.05 * target);
}

}  // namespace
}  // namespace dembond
