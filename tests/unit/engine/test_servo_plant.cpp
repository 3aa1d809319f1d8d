// The servos' plant (src/engine/servo_plant.hpp): K = sum of k l^2 / V over the touching
// contacts and the bonds, and the components of C = sum of k l^2 n n n n / V, on a grid of
// disks with jittered spacing (some neighbours touching, some not) and linear bonds. The
// terms are worked here from their definitions, and the sums taken by the rule of every sum of
// the step (parallel.hpp): per block of kReductionBlock items in item order, the pairs' blocks
// then the bonds', then the block sums in block order. The plant must give those bits on one
// thread and on several.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <utility>

#include "core/parallel.hpp"
#include "engine/servo_plant.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

using testing::add_disk;
using testing::add_linear_bond;
using testing::make_world;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Terms {
    std::vector<double> k_l2, nx, ny;  // per item, the pairs then the bonds (0 where absent)
};

// The five component products of one term, as the plant forms them.
void add_components(PlantStiffness& s, double k_l2, double nx, double ny) {
    const double xx = nx * nx, yy = ny * ny, xy = nx * ny;
    s.c_xxxx += k_l2 * xx * xx;
    s.c_yyyy += k_l2 * yy * yy;
    s.c_xxyy += k_l2 * xx * yy;
    s.c_xxxy += k_l2 * xx * xy;
    s.c_yyxy += k_l2 * yy * xy;
}

PlantStiffness divided(PlantStiffness s, double V) {
    for (double* v : {&s.K, &s.c_xxxx, &s.c_yyyy, &s.c_xxyy, &s.c_xxxy, &s.c_yyxy}) *v /= V;
    return s;
}

// Sums over items [0, n_pairs) and [n_pairs, size) each cut into blocks of kReductionBlock.
PlantStiffness blocked_sum(const Terms& t, std::size_t n_pairs, double V) {
    PlantStiffness total;
    const auto add_range = [&](std::size_t lo, std::size_t hi) {
        for (std::size_t b0 = lo; b0 < hi; b0 += kReductionBlock) {
            PlantStiffness block;
            for (std::size_t k = b0; k < std::min(hi, b0 + kReductionBlock); ++k) {
                block.K += t.k_l2[k];
                add_components(block, t.k_l2[k], t.nx[k], t.ny[k]);
            }
            total.K += block.K;
            total.c_xxxx += block.c_xxxx;
            total.c_yyyy += block.c_yyyy;
            total.c_xxyy += block.c_xxyy;
            total.c_xxxy += block.c_xxxy;
            total.c_yyxy += block.c_yyxy;
        }
    };
    add_range(0, n_pairs);
    add_range(n_pairs, t.k_l2.size());
    return divided(total, V);
}

PlantStiffness plain_sum(const Terms& t, double V) {
    PlantStiffness total;
    for (std::size_t k = 0; k < t.k_l2.size(); ++k) {
        total.K += t.k_l2[k];
        add_components(total, t.k_l2[k], t.nx[k], t.ny[k]);
    }
    return divided(total, V);
}

void expect_same_bits(const PlantStiffness& a, const PlantStiffness& b, const std::string& what) {
    EXPECT_TRUE(same_bits(a.K, b.K)) << what << ": K " << a.K << " vs " << b.K;
    EXPECT_TRUE(same_bits(a.c_xxxx, b.c_xxxx)) << what << ": c_xxxx";
    EXPECT_TRUE(same_bits(a.c_yyyy, b.c_yyyy)) << what << ": c_yyyy";
    EXPECT_TRUE(same_bits(a.c_xxyy, b.c_xxyy)) << what << ": c_xxyy";
    EXPECT_TRUE(same_bits(a.c_xxxy, b.c_xxxy)) << what << ": c_xxxy";
    EXPECT_TRUE(same_bits(a.c_yyxy, b.c_yyxy)) << what << ": c_yyxy";
}

// side x side disks of radius 1 mm, 1.95 mm apart on average with +-0.06 mm of jitter: about
// three quarters of the neighbour pairs touch (centres closer than 2 mm). Every
// `bond_every`-th horizontal pair (none if 0) is also bonded by a linear bond (kn random, rest
// length its distance).
void expect_blocked_sums(int side, int bond_every) {
    const double kn = 1e8;
    World w = make_world(Cell::rectangle(0.01 + 1.95e-3 * side + 0.01, 0.01 + 1.95e-3 * side + 0.01, false, false), kn);
    Random rng(20261220);
    for (int r = 0; r < side; ++r)
        for (int c = 0; c < side; ++c)
            add_disk(w, Vec2{0.01 + 1.95e-3 * c + rng.uniform(-6e-5, 6e-5), 0.01 + 1.95e-3 * r + rng.uniform(-6e-5, 6e-5)},
                     1e-3);
    const auto at = [&](int r, int c) { return r * side + c; };
    for (int r = 0; r < side; ++r)
        for (int c = 0; c < side; ++c) {
            // pairs sorted by (i, j): the right neighbour (i + 1) comes before the upper (i + side)
            if (c + 1 < side) {
                w.pairs.i.push_back(at(r, c));
                w.pairs.j.push_back(at(r, c + 1));
            }
            if (r + 1 < side) {
                w.pairs.i.push_back(at(r, c));
                w.pairs.j.push_back(at(r + 1, c));
            }
        }
    w.pairs.shear_force.assign(w.pairs.i.size(), 0.0);
    if (bond_every > 0)
        for (int r = 0; r < side; ++r)
            for (int c = 0; c + 1 < side; c += bond_every)
                add_linear_bond(w, at(r, c), at(r, c + 1), rng.uniform(1e8, 5e8), 5e7, 0.0);
    const std::size_t n_pairs = w.pairs.size(), n_bonds = w.bonds.size();

    // the terms from their definitions: a touching contact k l^2 = kn |b|^2 with n = b / |b|,
    // a bond kn0 (its damage factor: 1 for a linear bond) l0^2 along its present normal
    Terms t;
    std::size_t touching = 0;
    for (std::size_t k = 0; k < n_pairs; ++k) {
        const Vec2 b = w.disks.position[w.pairs.j[k]] - w.disks.position[w.pairs.i[k]];
        const bool touch = norm2(b) < 4e-6;
        touching += touch ? 1 : 0;
        t.k_l2.push_back(touch ? kn * norm2(b) : 0.0);
        t.nx.push_back(touch ? b.x / std::sqrt(norm2(b)) : 0.0);
        t.ny.push_back(touch ? b.y / std::sqrt(norm2(b)) : 0.0);
    }
    ASSERT_GT(touching, n_pairs / 2);
    ASSERT_LT(touching, n_pairs);
    for (std::size_t k = 0; k < n_bonds; ++k) {
        const Vec2 b = w.disks.position[w.bonds.j[k]] - w.disks.position[w.bonds.i[k]];
        const double l0 = w.bonds.rest_length[k];
        t.k_l2.push_back(w.bonds.kn0[k] * 1.0 * l0 * l0);
        t.nx.push_back(b.x / std::sqrt(norm2(b)));
        t.ny.push_back(b.y / std::sqrt(norm2(b)));
    }
    const double V = 3.5e-2;
    const PlantStiffness expected = blocked_sum(t, n_pairs, V);
    // with more than a block the order matters: the plain sum in item order has other bits, so
    // a plant that added in item order would fail here (up to one block of pairs and no bonds,
    // the two are the same sum)
    const PlantStiffness plain = plain_sum(t, V);
    const bool differs = !(same_bits(plain.K, expected.K) && same_bits(plain.c_xxxx, expected.c_xxxx) &&
                           same_bits(plain.c_yyyy, expected.c_yyyy) && same_bits(plain.c_xxyy, expected.c_xxyy));
    EXPECT_EQ(differs, n_pairs > kReductionBlock || n_bonds > 0) << side << " x " << side;

    for (int threads : {1, 2, 3}) {
        auto pool = threads > 1 ? std::make_unique<ThreadPool>(threads) : nullptr;
        ServoPlant plant;
        const std::string what = std::to_string(side) + " x " + std::to_string(side) + ", " + std::to_string(threads) + " thread(s)";
        expect_same_bits(plant.measure(w, true, V, nullptr, pool.get()), expected, what + ", components");
        const PlantStiffness only_k = plant.measure(w, false, V, nullptr, pool.get());
        EXPECT_TRUE(same_bits(only_k.K, expected.K)) << what << ": K without the components";
        EXPECT_EQ(only_k.c_xxxx, 0.0) << what << ": components not asked for";
    }
}

TEST(ServoPlant, SumsPerBlockOfItemsOnAnyNumberOfThreads) {
    // 19,800 pairs (19 whole blocks: on one thread groups of 8, 8 and then 4 with a short last
    // block; 2 at a time with the components) and 3,300 bonds (4 blocks, the last short)
    expect_blocked_sums(100, 3);
    // 16,020 pairs: 8 blocks, then a group of 8 whose last block is short
    expect_blocked_sums(90, 3);
    // 760 pairs and no bonds: one short block, the plain sum in item order
    expect_blocked_sums(20, 0);
}

// Two touching disks with the same centre have k l^2 = 0 and a normal 0 / 0: their products
// are NaN, so C's components are NaN, while K (which has no normal) stays finite. The plant
// skips the terms that add nothing, and this one adds NaN: it must not be skipped, among
// pairs that are skipped (not touching) before and after it in its block.
TEST(ServoPlant, CoincidentCentresMakeTheComponentsNaN) {
    World w = make_world(Cell::rectangle(0.1, 0.1, false, false), 1e8);
    for (const double x : {0.010, 0.0115, 0.0115, 0.013, 0.050})  // disks 1 and 2 coincide
        add_disk(w, Vec2{x, 0.05}, 1e-3);
    for (const auto& [i, j] : {std::pair{0, 1}, {0, 4}, {1, 2}, {1, 4}, {2, 3}, {3, 4}}) {
        w.pairs.i.push_back(i);
        w.pairs.j.push_back(j);
    }
    w.pairs.shear_force.assign(w.pairs.size(), 0.0);
    ServoPlant plant;
    const PlantStiffness c = plant.measure(w, true, 1e-2, nullptr, nullptr);
    EXPECT_TRUE(std::isfinite(c.K) && c.K > 0.0) << c.K;  // the pairs 0-1 and 2-3 touch
    EXPECT_TRUE(std::isnan(c.c_xxxx) && std::isnan(c.c_yyyy) && std::isnan(c.c_xxyy)) << c.c_xxxx;
    const PlantStiffness only_k = plant.measure(w, false, 1e-2, nullptr, nullptr);
    EXPECT_TRUE(same_bits(only_k.K, c.K));
}

}  // namespace
}  // namespace dembond
