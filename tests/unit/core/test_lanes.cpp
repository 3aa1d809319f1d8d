// The lane seam (src/core/lanes.hpp): each law template gives every AVX-512 lane the bits
// that its scalar instantiation gives one double (a NaN: a NaN, see same()), on random inputs
// with signed zeros, NaNs, infinities and ties between the compared values mixed in; and the lane building blocks
// (max, min, select, sign, comparisons) follow the scalar operators on exactly those values.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "bond/trent_secant.hpp"
#include "contact/linear_contact.hpp"
#include "contact/rolling_resistance.hpp"
#include "engine/integration_law.hpp"
#include "engine/kernels.hpp"
#include "core/lanes.hpp"

namespace dembond {
namespace {

#if DEMBOND_AVX512

using lanes::Lanes8;
using Eight = std::array<double, 8>;

// The same bits, or both NaN: which operand's NaN a product propagates, and so its sign, is not
// fixed even between two scalar builds (the compiler may swap the operands of a multiply or
// fold x * -1 into -x: IEEE 754 leaves a NaN result's sign unspecified), so the engine's
// promise of the scalar bits is for numbers; a NaN stays a NaN on every path.
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

Lanes8 load(const Eight& a) { return _mm512_loadu_pd(a.data()); }
Eight store(Lanes8 v) {
    Eight a;
    _mm512_storeu_pd(a.data(), v);
    return a;
}

// Values of every sign and size, the special ones often: each law sees zeros of both signs,
// NaN, infinities, and equal operands where it compares.
class Inputs {
public:
    explicit Inputs(std::uint64_t seed) : rng_(seed) {}
    double next() {
        static constexpr double kSpecial[] = {0.0, -0.0, 1.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                                              std::numeric_limits<double>::infinity(),
                                              -std::numeric_limits<double>::infinity(), 0.5};
        const int pick = static_cast<int>(rng_() % 16);
        if (pick < 2) return kSpecial[rng_() % 8];
        const double mantissa = std::uniform_real_distribution<double>(-1.0, 1.0)(rng_);
        return std::ldexp(mantissa, static_cast<int>(rng_() % 40) - 20);
    }
    Eight eight() {
        Eight a;
        for (double& x : a) x = next();
        return a;
    }
    Eight positive() {  // stiffnesses, masses, time steps
        Eight a;
        for (double& x : a) x = std::abs(next()) + 1e-3;
        return a;
    }

private:
    std::mt19937_64 rng_;
};

constexpr int kGroups = 4000;  // 32,000 lanes per law, a few milliseconds

// f(double...) for each lane against f(Lanes8...) on the 8 lanes at once.
template <class Scalar, class Vector>
void expect_same_lanes(const char* what, const std::array<Eight, 6>& in, Scalar scalar, Vector vector) {
    const Eight v = store(vector(load(in[0]), load(in[1]), load(in[2]), load(in[3]), load(in[4]), load(in[5])));
    for (int l = 0; l < 8; ++l) {
        const double s = scalar(in[0][l], in[1][l], in[2][l], in[3][l], in[4][l], in[5][l]);
        ASSERT_TRUE(same(s, v[l])) << what << ", lane " << l << ": scalar " << s << ", vector " << v[l] << " from "
                                   << in[0][l] << ", " << in[1][l] << ", " << in[2][l] << ", " << in[3][l] << ", "
                                   << in[4][l] << ", " << in[5][l];
    }
}

TEST(LaneTemplates, BuildingBlocksFollowTheScalarOperators) {
    Inputs rng(11);
    for (int g = 0; g < kGroups; ++g) {
        std::array<Eight, 6> in{rng.eight(), rng.eight(), rng.eight(), rng.eight(), rng.eight(), rng.eight()};
        for (int l = 0; l < 8; l += 3) in[1][l] = in[0][l];  // ties
        auto both = [&](const char* what, auto f) {
            expect_same_lanes(
                what, in, [&](double a, double b, double c, double d, double, double) { return f(a, b, c, d); },
                [&](Lanes8 a, Lanes8 b, Lanes8 c, Lanes8 d, Lanes8, Lanes8) { return f(a, b, c, d); });
        };
        both("max", [](auto a, auto b, auto, auto) { return lanes::max(a, b); });
        both("min", [](auto a, auto b, auto, auto) { return lanes::min(a, b); });
        both("sign", [](auto a, auto, auto, auto) { return lanes::sign(a); });
        both("abs", [](auto a, auto, auto, auto) { return lanes::abs(a); });
        both("neg", [](auto a, auto, auto, auto) { return -a; });
        both("copysign", [](auto a, auto b, auto, auto) { return lanes::copysign(a, b); });
        both("sqrt", [](auto a, auto, auto, auto) { return lanes::sqrt(a); });
        both("a < b", [](auto a, auto b, auto c, auto d) { return lanes::select(a < b, c, d); });
        both("a <= b", [](auto a, auto b, auto c, auto d) { return lanes::select(a <= b, c, d); });
        both("a > b", [](auto a, auto b, auto c, auto d) { return lanes::select(a > b, c, d); });
        both("a >= b", [](auto a, auto b, auto c, auto d) { return lanes::select(a >= b, c, d); });
        both("a == b", [](auto a, auto b, auto c, auto d) { return lanes::select(a == b, c, d); });
        both("a != b", [](auto a, auto b, auto c, auto d) { return lanes::select(a != b, c, d); });
        both("!(a >= b)", [](auto a, auto b, auto c, auto d) { return lanes::select(!(a >= b), c, d); });
        both("arithmetic", [](auto a, auto b, auto c, auto d) { return (a + b) * c - d / b; });
    }
    // the cases the scalar code relies on, by hand: std::max(-0, +0) is -0, std::max(NaN, 0) NaN
    const Eight m = store(lanes::max(Lanes8(-0.0), Lanes8(0.0)));
    EXPECT_TRUE(std::signbit(m[0]));
    EXPECT_TRUE(std::isnan(store(lanes::max(Lanes8(std::nan("")), Lanes8(0.0)))[0]));
    EXPECT_EQ(store(lanes::max(Lanes8(0.0), Lanes8(std::nan(""))))[0], 0.0);
}

TEST(LaneTemplates, LinearContactLawGivesTheScalarBits) {
    Inputs rng(12);
    const LinearContactLaw law{1.3e8, 0.7e8, 0.45};
    for (int g = 0; g < kGroups; ++g) {
        const std::array<Eight, 6> in{rng.eight(), rng.eight(), rng.eight(), rng.positive(), rng.positive(), rng.eight()};
        const Lanes8 dt(2.5e-6);
        // the forces, the new history and each energy term, for every lane
        for (int out = 0; out < 6; ++out) {
            auto pick = [out](const auto& f, const auto& h, const auto& e) {
                switch (out) {
                    case 0: return f.normal;
                    case 1: return f.shear;
                    case 2: return h;
                    case 3: return e.normal_dashpot;
                    case 4: return e.friction;
                    default: return e.shear_dashpot;
                }
            };
            expect_same_lanes(
                "linear_contact_law", in,
                [&](double overlap, double vn, double vt, double cn, double cs, double history) {
                    ContactDissipationOf<double> e;
                    const auto f = linear_contact_law<true, double>(law, overlap, vn, vt, cn, cs, 2.5e-6, history, e);
                    return pick(f, history, e);
                },
                [&](Lanes8 overlap, Lanes8 vn, Lanes8 vt, Lanes8 cn, Lanes8 cs, Lanes8 history) {
                    ContactDissipationOf<Lanes8> e;
                    const auto f = linear_contact_law<true, Lanes8>(law, overlap, vn, vt, cn, cs, dt, history, e);
                    return pick(f, history, e);
                });
        }
    }
}

TEST(LaneTemplates, RollingResistanceGivesTheScalarBits) {
    // src/contact/rolling_resistance.hpp: the radius, the stiffness, the new moment and the slip
    Inputs rng(17);
    const RollingResistanceLaw law{0.3, 0.8 * 0.7e8};
    for (int g = 0; g < kGroups; ++g) {
        const std::array<Eight, 6> in{rng.positive(), rng.positive(), rng.eight(), rng.eight(), rng.eight(), rng.eight()};
        for (int out = 0; out < 3; ++out) {
            expect_same_lanes(
                "rolling_resistance", in,
                [&](double ri, double rj, double normal, double dtheta, double moment, double) {
                    double slip = 0.0;
                    const double r = rolling_radius(ri, rj);
                    rolling_resistance(law, r, normal, dtheta, moment, slip);
                    return out == 0 ? rolling_stiffness(law, r) : out == 1 ? moment : slip;
                },
                [&](Lanes8 ri, Lanes8 rj, Lanes8 normal, Lanes8 dtheta, Lanes8 moment, Lanes8) {
                    Lanes8 slip(0.0);
                    const Lanes8 r = rolling_radius(ri, rj);
                    rolling_resistance(law, r, normal, dtheta, moment, slip);
                    return out == 0 ? rolling_stiffness(law, r) : out == 1 ? moment : slip;
                });
        }
    }
}

TEST(LaneTemplates, TrentSecantLawAndBondDashpotsGiveTheScalarBits) {
    Inputs rng(13);
    for (int g = 0; g < kGroups; ++g) {
        const std::array<Eight, 6> in{rng.positive(), rng.positive(), rng.positive(), rng.eight(), rng.eight(), rng.eight()};
        const trent::DamageFactors f{g % 2 ? 1.0 : 0.75, 0.5, g % 3 ? 1.0 : 0.25};
        for (int out = 0; out < 3; ++out) {
            auto pick = [out](const auto& s) { return out == 0 ? s.fn : out == 1 ? s.fs : s.moment; };
            expect_same_lanes(
                "secant_law", in,
                [&](double kn, double ks, double kr, double un, double us, double th) {
                    return pick(trent::secant_law<double>(f, kn, ks, kr, un, us, th));
                },
                [&](Lanes8 kn, Lanes8 ks, Lanes8 kr, Lanes8 un, Lanes8 us, Lanes8 th) {
                    return pick(trent::secant_law<Lanes8>(f, kn, ks, kr, un, us, th));
                });
        }
        for (int out = 0; out < 3; ++out) {
            auto dashpots = [out](auto zeta, auto meff, auto kn, auto ks, auto vn, auto vt) {
                auto fn = vn * kn, fs = vt * ks;
                const auto work = kernels::bond_dashpots(zeta, meff, kn, ks, vn, vt, decltype(vn)(1e-6), fn, fs);
                return out == 0 ? fn : out == 1 ? fs : work;
            };
            expect_same_lanes("bond_dashpots", in, dashpots, dashpots);
        }
    }
}

TEST(LaneTemplates, TrentCriterionGivesTheScalarBits) {
    // the damage factor of eq. 2, the per-lane secant law, the stresses over the loaded width,
    // S(c) and the settled criterion (both masks, as 0 / 1 through select), per lane
    Inputs rng(17);
    const auto as_value = [](auto mask) { return lanes::select(mask, 1.0, 0.0); };
    for (int g = 0; g < kGroups; ++g) {
        std::array<Eight, 6> in{rng.positive(), rng.eight(), rng.eight(), rng.eight(), rng.positive(), rng.eight()};
        for (int l = 0; l < 8; l += 4) in[2][l] = in[1][l];  // ties between the stresses' inputs
        auto both = [&](const char* what, auto f) { expect_same_lanes(what, in, f, f); };
        both("linear_damage_factor", [](auto a, auto b, auto, auto, auto, auto) { return trent::linear_damage_factor(a, b); });
        for (int out = 0; out < 3; ++out)
            both("secant_law, per-lane factors", [out](auto f, auto kn, auto un, auto us, auto k, auto th) {
                using L = decltype(f);
                const auto s = trent::secant_law<L>(f, f * L(0.5), L(1.0) - f, kn, k, kn * k, un, us, th);
                return out == 0 ? s.fn : out == 1 ? s.fs : s.moment;
            });
        for (const bool ligament : {false, true})
            both("loaded_half_width", [ligament](auto r, auto a, auto b, auto, auto, auto) {
                return trent::loaded_half_width<decltype(r)>(ligament, r, a, b);
            });
        for (int out = 0; out < 2; ++out)
            both("stress_over_width", [out](auto h, auto fn, auto fs, auto m, auto, auto) {
                const auto s = trent::stress_over_width<decltype(h)>(h, fn, fs, m);
                return out == 0 ? s.normal : s.shear;
            });
        both("griffith_strength_of", [](auto num, auto, auto, auto, auto den, auto c) {
            return trent::griffith_strength_of<decltype(num)>(num, den, c);
        });
        for (int out = 0; out < 4; ++out)
            both("settle_criterion", [out, &as_value](auto div, auto sn, auto ss, auto, auto strength, auto) {
                using L = decltype(div);
                const auto c = trent::settle_criterion<L>(div, L(0.0), trent::StressOf<L>{sn, ss}, strength);
                return out == 0 ? c.tension : out == 1 ? c.shear : out == 2 ? as_value(c.below) : as_value(c.above);
            });
    }
}

TEST(LaneTemplates, IntegrationLawGivesTheScalarBits) {
    Inputs rng(14);
    for (int g = 0; g < kGroups; ++g) {
        const std::array<Eight, 6> in{rng.eight(), rng.eight(), rng.positive(), rng.positive(), rng.eight(), rng.eight()};
        for (int out = 0; out < 4; ++out) {
            // one damped step of a degree of freedom: velocity v, force f, dt, inverse mass
            auto step = [out](auto v, auto f, auto dt, auto im, auto, auto) {
                const auto fd = local_damping(0.7, f, v);
                const auto v1 = velocity_step(v, f + fd, dt, im);
                const auto w1 = spin_step(v, f + fd, dt, im);
                const auto work = damping_work(damping_power(fd, v, v1), damping_power(fd, v, w1),
                                               damping_spin_power(fd, v, w1), dt);
                return out == 0 ? fd : out == 1 ? v1 : out == 2 ? w1 : work;
            };
            expect_same_lanes("integration", in, step, step);
        }
    }
}

#else

TEST(LaneTemplates, BuildingBlocksFollowTheScalarOperators) {
    GTEST_SKIP() << "this build has no AVX-512 lane types (DEMBOND_AVX512 = 0): the scalar path alone runs";
}

#endif

// lanes::hypot is std::hypot inline: the same bits for every pair of doubles (it calls
// std::hypot outside the range its own form covers), in its scalar form and in each of 8 lanes
// (where lanes outside that range take the library one by one). Random magnitudes over the
// whole range (subnormals, the scaling thresholds 2^-459 and 2^511, the cut-off ratio 2^-54),
// ratios near the two forms' boundary h = 2 ay, zeros, infinities and NaN; 4 million pairs.
// (GNU libc on x86-64 is built for the baseline processor, without fused multiply-adds, which
// this form follows; a libc built with them would fail here, not be skipped.)
TEST(ExactHypot, GivesTheBitsOfTheLibrary) {
#if !defined(__GLIBC__) || __GLIBC__ < 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ < 35)
    GTEST_SKIP() << "the C library is not GNU libc 2.35 or later: lanes::hypot follows that one's std::hypot";
#endif
    auto same_or_nan = [](double x, double y) {
        return std::memcmp(&x, &y, sizeof x) == 0 || (std::isnan(x) && std::isnan(y));
    };
#if DEMBOND_AVX512
    Eight lane_a{}, lane_b{}, lane_libm{};
#endif
    std::mt19937_64 rng(20261220);
    std::uniform_real_distribution<double> unit(0.5, 1.0);
    auto magnitude = [&](int lo, int hi) {
        return std::ldexp(unit(rng), lo + static_cast<int>(rng() % static_cast<std::uint64_t>(hi - lo + 1)));
    };
    auto sign = [&](double v) { return rng() % 2 ? v : -v; };
    constexpr double kSpecial[] = {0.0, std::numeric_limits<double>::infinity(),
                                   std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::denorm_min(),
                                   std::numeric_limits<double>::max(), 0x1p511, 0x1p-459, 0x1p-54};
    std::size_t checked = 0, in_own_form = 0;
    for (int k = 0; k < 4'000'000; ++k) {
        double a, b;
        switch (k % 8) {
            case 0:  // anything
                a = magnitude(-1074, 1023);
                b = magnitude(-1074, 1023);
                break;
            case 1:  // near the thresholds of the scaled ranges
                a = magnitude(505, 516);
                b = a * magnitude(-70, 0);
                break;
            case 2:
                a = magnitude(-465, -450);
                b = a * magnitude(-8, 8);
                break;
            case 3:  // near the cut-off ratio 2^-54
                a = magnitude(-100, 100);
                b = std::ldexp(a, -54) * std::uniform_real_distribution<double>(0.9, 1.1)(rng);
                break;
            case 4:  // near the boundary of the two forms, ay = h / 2 (ay / ax near 1 / sqrt(3))
                a = magnitude(-60, 60);
                b = a * std::uniform_real_distribution<double>(0.57, 0.58)(rng);
                break;
            case 5:  // comparable magnitudes, as a bond's stresses are
                a = magnitude(0, 30);
                b = a * unit(rng) * 2.0;
                break;
            case 6:  // a special value with anything
                a = kSpecial[rng() % 8];
                b = rng() % 2 ? kSpecial[rng() % 8] : magnitude(-1074, 1023);
                break;
            default:  // the common range
                a = magnitude(-400, 400);
                b = magnitude(-400, 400);
                break;
        }
        a = sign(a);
        b = sign(b);
        const double mine = lanes::hypot(a, b), libm = std::hypot(a, b);
        ASSERT_TRUE(same_or_nan(mine, libm))
            << std::hexfloat << "hypot(" << a << ", " << b << "): " << mine << " against the library's " << libm;
        ++checked;
#if DEMBOND_AVX512
        // 8 consecutive pairs (of the 8 cases above) as one Lanes8
        lane_a[k % 8] = a;
        lane_b[k % 8] = b;
        lane_libm[k % 8] = libm;
        if (k % 8 == 7) {
            const Eight v = store(lanes::hypot(load(lane_a), load(lane_b)));
            for (int l = 0; l < 8; ++l)
                ASSERT_TRUE(same_or_nan(v[l], lane_libm[l]))
                    << std::hexfloat << "lane " << l << ": hypot(" << lane_a[l] << ", " << lane_b[l] << "): " << v[l]
                    << " against the library's " << lane_libm[l];
        }
#endif
        const double ax = std::max(std::abs(a), std::abs(b)), ay = std::min(std::abs(a), std::abs(b));
        if (ax <= 0x1p511 && ay >= 0x1p-459 && ay > 0x1p-54 * ax) ++in_own_form;
    }
    // a good share took lanes::hypot's own form, not the delegation (about 45 %: the pairs of
    // case 0 mostly differ by more than 2^54)
    EXPECT_GT(in_own_form, checked / 3);
}

}  // namespace
}  // namespace dembond
