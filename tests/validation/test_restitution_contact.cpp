// The restitution contact law (docs/model.md §4d): its normal dashpot is set from the
// coefficient of restitution e, so a head-on collision, of two disks or of a disk and a wall,
// must come out with the relative speed e times the approach speed, whatever the speed and
// whatever damping_ratio says (the law does not read it).
//
// The contact is a damped oscillator of m* and kn that ends where the overlap does (the
// dashpot is not clipped): after half a damped period the speed is e times the approach
// speed, exactly, in continuous time. The leapfrog's error in where the contact starts and
// ends is O(omega dt) (~1e-3 here: about 2000 steps per contact), inside the 1 % tolerance;
// a ratio made as -ln e / pi (the undamped period's) would miss it by 2 % at e = 0.5 and 9 %
// at e = 0.3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "contact/restitution_contact.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

using testing::add_disk;
using testing::make_world;

constexpr double kR = 1e-3, kKn = 1e8, kDt = 1e-8;

World restitution_world(double e) {
    World w = make_world(Cell{}, kKn, 0.5 * kKn, 0.0, 0.7);  // damping_ratio 0.7: not the law's
    w.disk_material.contact_model = ContactModel::linear_restitution;
    w.disk_material.restitution = e;
    return w;
}

// Steps until the contacts (pairs and walls) have ended; returns the contact's steps.
int run_through_contact(Simulation& sim, const std::function<bool()>& touching) {
    int steps = 0;
    for (int s = 0; s < 200000; ++s) {
        sim.step();
        if (touching()) {
            ++steps;
        } else if (steps > 0) {
            break;
        }
    }
    return steps;
}

TEST(RestitutionContact, DampingRatioInvertsTheRestitution) {
    for (double e : {0.05, 0.3, 0.5, 0.9, 0.999}) {
        const double zeta = restitution_damping_ratio(e);
        EXPECT_NEAR(std::exp(-zeta * testing::kPi / std::sqrt(1.0 - zeta * zeta)), e, 1e-12 * e) << e;
    }
    EXPECT_EQ(restitution_damping_ratio(1.0), 0.0);
}

TEST(RestitutionContact, HeadOnCollisionRestitutesE) {
    for (double e : {0.3, 0.5, 0.9}) {
        for (double speed : {0.02, 0.5}) {
            World w = restitution_world(e);
            add_disk(w, {0.0, 0.0}, kR);
            add_disk(w, {2.0 * kR + 1e-9, 0.0}, kR, {-speed, 0.0});
            w.dt = kDt;
            Simulation sim(std::move(w), SimulationOptions::from_environment());
            const int steps = run_through_contact(sim, [&] { return sim.touching_pairs() > 0; });
            const auto& d = sim.world().disks;
            const double measured = (d.velocity[1].x - d.velocity[0].x) / speed;
            std::printf("[ measured ] e %.2f at %.2f m/s: %.6f (%d contact steps)\n", e, speed, measured, steps);
            EXPECT_GT(steps, 1000);
            EXPECT_NEAR(measured, e, 0.01 * e) << "e " << e << ", speed " << speed;
            EXPECT_GT(sim.world().damping_work, 0.0);
        }
    }
}

TEST(RestitutionContact, DiskOnAWallRestitutesE) {
    // the wall is the second body, of infinite mass: m* is the disk's mass
    for (double e : {0.3, 0.8}) {
        World w = restitution_world(e);
        w.walls.push_back(Wall{"floor", {0.0, 0.0}, {0.0, 1.0}, {}, true, {}});
        const double speed = 0.1;
        add_disk(w, {0.0, kR + 1e-9}, kR, {0.0, -speed});
        w.dt = kDt;
        Simulation sim(std::move(w), SimulationOptions::from_environment());
        const auto& d = sim.world().disks;
        run_through_contact(sim, [&] { return d.position[0].y < d.radius[0]; });
        EXPECT_NEAR(d.velocity[0].y / speed, e, 0.01 * e) << "e " << e;
    }
}

}  // namespace
}  // namespace dembond
