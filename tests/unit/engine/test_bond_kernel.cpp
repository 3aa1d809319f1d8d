// The AVX-512 bond kernel (bonds8_avx512, src/engine/kernels_avx512.hpp) against the scalar
// bond evaluation it stands in for (evaluate_bond<true>, src/engine/kernels.hpp), on random
// groups of adversarial bonds: several cements per group (both damage laws, both stress
// measures, edge values of T, E and nu), linear bond materials, radii, alphas and betas at and
// next to their limits, stiffnesses scaled so that the criterion lands within 1e-12 of the
// strength, open and periodic cells with zero components of the branch vector, coincident
// disks, unbreakable bonds and materials, damping, and infinite or NaN stored displacements.
// Every lane the kernel marks as evaluated must give evaluate_bond's bits; every other lane
// must be left as it was (evaluate_bond takes it in the bond loop); and the kernel must
// evaluate each kind of bond it is meant for, and none of the others.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "bond/damage_memo.hpp"
#include "engine/kernels_avx512.hpp"

namespace dembond::kernels {
namespace {

#if DEMBOND_AVX512

// The same bits, or both NaN: which operand's NaN a product propagates, and so its sign, is not
// fixed even between two scalar builds (the compiler may swap the operands of a multiply or
// fold x * -1 into -x: IEEE 754 leaves a NaN result's sign unspecified), so the engine's
// promise of the scalar bits is for numbers; a NaN stays a NaN on every path.
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }
// Untouched: the very bits that were stored, a NaN's included.
bool untouched(double now, double before) { return std::memcmp(&now, &before, sizeof now) == 0; }

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint64_t kSeed = 20261220;
constexpr int kRounds = 300;  // 300 x 32 bonds, a few milliseconds
constexpr int kGroups = 4;    // groups of 8 bonds per round
constexpr std::size_t kBonds = 8 * kGroups;
constexpr std::size_t kDisks = 2 * kBonds + 3;

class Draw {
public:
    explicit Draw(std::uint64_t seed) : rng_(seed) {}
    double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
    double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
    int pick(int n) { return static_cast<int>(rng_() % static_cast<std::uint64_t>(n)); }
    bool one_in(int n) { return pick(n) == 0; }
    template <std::size_t N>
    double one_of(const double (&values)[N]) {
        return values[pick(static_cast<int>(N))];
    }

private:
    std::mt19937_64 rng_;
};

// The bond arrays that BondSetup points into (its state is written by both evaluations).
struct Bonds {
    std::vector<std::int32_t> i, j, material;
    std::vector<std::uint8_t> breakable;
    std::vector<double> radius, alpha, delta, rest, kn0, ks0, kr0, beta, shear, rolling, fn, fs, moment;
};

struct Round {
    std::vector<BondMaterial> materials;
    std::vector<MaterialFlags> flags;
    bool periodic = false;
    Cell cell;
    std::vector<Vec2> x, v;
    std::vector<double> w, disk_radius, im;
    Bonds bonds;
    double dt = 1e-4;

    BondSetup setup(Bonds& b, DamageFactorMemo& memo) const {
        return BondSetup{b.i.data(),     b.j.data(),       b.material.data(), b.breakable.data(), b.radius.data(),
                         b.alpha.data(), b.delta.data(),   b.rest.data(),     b.kn0.data(),       b.ks0.data(),
                         b.kr0.data(),   b.beta.data(),    b.shear.data(),    b.rolling.data(),   b.fn.data(),
                         b.fs.data(),    b.moment.data(),  flags.data(),      materials.data(),   x.data(),
                         v.data(),       w.data(),         disk_radius.data(), im.data(),         Mat2{},
                         true,           cell,             dt,                &memo};
    }
};

// One in ten a linear bond; else a cement with T, E and nu at their edges now and then
// (zero, tiny, infinite, NaN; nu = -1 makes 1 + nu zero), either damage law and stress measure.
BondMaterial draw_material(Draw& d) {
    BondMaterial m;
    if (d.one_in(10)) {
        m.law = LinearBondSprings{};
    } else {
        TrentCement c;
        const double Ts[] = {1.0, 0.0, 1e-300, kInf, kNaN, 300.0, 2.0, d.log_uniform(1e-3, 1e3)};
        const double Es[] = {1e9, 0.0, 1e300, d.log_uniform(1e5, 1e11)};
        const double nus[] = {0.25, 0.0, -1.0, -1.5, 0.49, kNaN, -0.999999999};
        c.T = d.pick(3) != 0 ? d.one_of(Ts) : d.log_uniform(1e-2, 1e2);
        c.E = d.pick(3) != 0 ? d.one_of(Es) : 1e9;
        c.nu = d.one_in(3) ? d.one_of(nus) : 0.25;
        c.damage_law = d.one_in(4) ? DamageLaw::exact : DamageLaw::linear;
        c.stress_measure = d.one_in(2) ? BondStressMeasure::ligament : BondStressMeasure::nominal;
        m.law = c;
    }
    m.breakable = !d.one_in(5);
    m.damping_ratio = d.one_in(2) ? 0.0 : d.uniform(0.0, 0.5);
    return m;
}

// beta: signed zeros, denormals, alpha itself and the doubles just below it, above alpha, NaN,
// and ordinary cracks.
double draw_beta(Draw& d, double alpha) {
    switch (d.pick(16)) {
        case 0: return 0.0;
        case 1: return -0.0;
        case 2: return -d.uniform(0.0, 0.5);
        case 3: return 1e-300;
        case 4: return 5e-324;
        case 5: return alpha;
        case 6: return std::nextafter(alpha, 0.0);
        case 7: return alpha * (1.0 - 1e-15);
        case 8: return alpha + 0.1;
        case 9: return kNaN;
        default: return d.uniform(0.0, 1.0) * alpha;
    }
}

Round draw_round(Draw& d) {
    Round r;
    r.materials.resize(static_cast<std::size_t>(1 + d.pick(4)));
    for (BondMaterial& m : r.materials) {
        m = draw_material(d);
        r.flags.push_back({std::holds_alternative<TrentCement>(m.law), m.breakable, m.damping_ratio});
    }
    r.periodic = d.one_in(2);
    r.cell = Cell::rectangle(10.0, 10.0, r.periodic, r.periodic);
    for (std::size_t q = 0; q < kDisks; ++q) {
        r.x.push_back({d.uniform(0.0, 10.0), d.uniform(0.0, 10.0)});
        r.v.push_back(d.one_in(8) ? Vec2{0.0, 0.0} : Vec2{d.uniform(-1.0, 1.0), d.uniform(-1.0, 1.0)});
        r.w.push_back(d.uniform(-1.0, 1.0));
        r.disk_radius.push_back(d.uniform(0.05, 0.2));
        r.im.push_back(d.pick(3) != 0 ? 1.0 : d.uniform(0.5, 2.0));
    }
    Bonds& b = r.bonds;
    const int n = static_cast<int>(kDisks);
    for (std::size_t k = 0; k < kBonds; ++k) {
        // runs of bonds on one first disk (the kernel's contiguous load) or any disk
        const std::int32_t i = d.one_in(2) ? static_cast<std::int32_t>(k / 3) : d.pick(n);
        std::int32_t j = d.pick(n);
        if (j == i) j = (i + 1) % n;
        // j next to i, now and then on the same x or y (a zero component; both: coincident)
        r.x[j] = {r.x[i].x + d.uniform(-0.4, 0.4), r.x[i].y + d.uniform(-0.4, 0.4)};
        if (d.one_in(20)) r.x[j].x = r.x[i].x;
        if (d.one_in(20)) r.x[j].y = r.x[i].y;
        b.i.push_back(i);
        b.j.push_back(j);
        b.material.push_back(d.pick(static_cast<int>(r.materials.size())));
        b.breakable.push_back(d.one_in(6) ? 0 : 1);
        const double radii[] = {0.0, 1e-300, -0.1, 1e-160};
        b.radius.push_back(d.one_in(8) ? d.one_of(radii) : d.uniform(0.05, 0.2));
        const double alphas[] = {0.0, kNaN, 1e-300};
        const double alpha = d.one_in(10) ? d.one_of(alphas) : d.uniform(0.1, 0.9);
        b.alpha.push_back(alpha);
        b.beta.push_back(draw_beta(d, alpha));
        b.delta.push_back(d.uniform(0.01, 0.2));
        b.rest.push_back(d.one_in(30) ? (d.one_in(2) ? -kInf : 1e300) : d.uniform(0.1, 0.5));
        b.kn0.push_back(d.one_in(40) ? 1e305 : d.log_uniform(1e6, 1e10));
        b.ks0.push_back(d.one_in(6) ? 0.0 : d.log_uniform(1e6, 1e10));
        b.kr0.push_back(d.one_in(6) ? 0.0 : d.log_uniform(1e2, 1e6));
        const double shear = d.pick(5) != 0 ? d.uniform(-1e-3, 1e-3) : 0.0;
        const double rolling = d.pick(5) != 0 ? d.uniform(-1e-3, 1e-3) : 0.0;
        b.shear.push_back(d.one_in(30) ? (d.one_in(2) ? kInf : -kNaN) : shear);
        b.rolling.push_back(d.one_in(30) ? (d.one_in(2) ? -kInf : kNaN) : rolling);
        b.fn.push_back(d.uniform(-1.0, 1.0));
        b.fs.push_back(d.uniform(-1.0, 1.0));
        b.moment.push_back(d.uniform(-1.0, 1.0));
    }
    return r;
}

// Scales the stiffnesses of about two in three cement bonds so that this step's effective
// stress (eq. 5, from the full law's functions) lands within 3e-12 of the strength, in steps
// of 1e-13 on either side: some fall in the 1e-12 band of the squares that hypot decides,
// which the kernel must leave, and the rest must get the scalar decision and bits.
void aim_at_strength(Round& r, Draw& d) {
    Bonds probe = r.bonds;  // bond_rates reads the stored displacements; nothing is written
    DamageFactorMemo memo;
    memo.resize(kBonds);
    const BondSetup s = r.setup(probe, memo);
    Bonds& b = r.bonds;
    for (std::size_t k = 0; k < kBonds; ++k) {
        if (d.one_in(3)) continue;
        const auto* c = std::get_if<TrentCement>(&r.materials[static_cast<std::size_t>(b.material[k])].law);
        if (c == nullptr) continue;
        const Vec2 bv = s.cell.minimum_image(s.x[b.j[k]] - s.x[b.i[k]]);
        BondKinematicsOf<double> q =
            bond_geometry(lane_vec2(bv), s.disk_radius[b.i[k]], s.disk_radius[b.j[k]], b.rest[k]);
        const Vec2 vrel = plus_gradient(s.zero_L, s.v[b.j[k]] - s.v[b.i[k]], s.L, bv);
        bond_rates(q, lane_vec2(vrel), s.w[b.i[k]], s.w[b.j[k]], b.shear[k], b.rolling[k], s.dt);
        const trent::SecantForces f =
            trent::secant_forces(trent::damage_factors(c->damage_law, b.alpha[k], b.beta[k], b.delta[k]),
                                 trent::Stiffness{b.kn0[k], b.ks0[k], b.kr0[k]},
                                 trent::Displacements{q.un, q.us, q.theta_r});
        const double e = trent::effective_stress(
            *c, trent::bond_stress(*c, b.radius[k], b.alpha[k], b.beta[k], f.fn, f.fs, f.moment));
        const double S = trent::griffith_strength(*c, b.beta[k] * b.radius[k]);
        if (!(e > 0.0) || !std::isfinite(e) || !(S > 0.0) || !std::isfinite(S)) continue;
        const double lambda = S / e * (1.0 + (d.pick(61) - 30) * 1e-13);
        b.kn0[k] *= lambda;
        b.ks0[k] *= lambda;
        b.kr0[k] *= lambda;
    }
}

// The kinds of bonds: the four the kernel is meant to evaluate (where its checks pass), and
// the ones it must always leave to evaluate_bond (a crack under the exact law, a linear bond,
// beta >= alpha, a NaN in beta or alpha).
enum Category { kIntactUnbreakable, kIntactBreakable, kCrackedUnbreakable, kCrackedBreakable, kOther, kCategories };
constexpr const char* kCategoryNames[kCategories] = {"intact unbreakable", "intact breakable",
                                                     "cracked linear-law unbreakable", "cracked linear-law breakable",
                                                     "other (exact-law crack, linear bond, beta >= alpha, NaN)"};

Category category_of(const Round& r, std::size_t k) {
    const Bonds& b = r.bonds;
    const std::size_t m = static_cast<std::size_t>(b.material[k]);
    const auto* c = std::get_if<TrentCement>(&r.materials[m].law);
    const bool breakable = r.flags[m].breakable && b.breakable[k] != 0;
    if (c == nullptr || !(b.beta[k] < b.alpha[k])) return kOther;
    if (b.beta[k] <= 0.0) return breakable ? kIntactBreakable : kIntactUnbreakable;
    if (c->damage_law == DamageLaw::linear) return breakable ? kCrackedBreakable : kCrackedUnbreakable;
    return kOther;
}

struct Tally {
    long evaluated[kCategories] = {}, declined[kCategories] = {};
    long mismatches = 0;
    std::string first_mismatches;  // the first few, for the failure message

    void mismatch(int round, std::size_t k, Category c, const std::string& what) {
        if (++mismatches <= 5) {
            std::ostringstream line;
            line << "round " << round << ", bond " << k << " (" << kCategoryNames[c] << "): " << what << "\n";
            first_mismatches += line.str();
        }
    }
};

// Runs the kernel over the round's groups on one copy of the bonds and evaluate_bond<true>
// bond by bond on another, and compares.
void compare_round(const Round& r, int round, Tally& t) {
    Bonds kernel = r.bonds, scalar = r.bonds;
    DamageFactorMemo kernel_memo, scalar_memo;
    kernel_memo.resize(kBonds);
    scalar_memo.resize(kBonds);
    const BondSetup sk = r.setup(kernel, kernel_memo), ss = r.setup(scalar, scalar_memo);
    const BondMaterialLanes ml = bond_material_lanes(r.materials, r.flags);
    const Bonds& before = r.bonds;
    BondStage st;
    for (std::size_t k0 = 0; k0 < kBonds; k0 += 8) {
        const __mmask8 done = r.periodic ? bonds8_avx512<CellKind::periodic_box>(sk, ml, kDisks, k0, st, k0)
                                         : bonds8_avx512<CellKind::open>(sk, ml, kDisks, k0, st, k0);
        for (std::size_t l = 0; l < 8; ++l) {
            const std::size_t k = k0 + l;
            const Category c = category_of(r, k);
            if (((done >> l) & 1u) == 0) {
                ++t.declined[c];
                if (!untouched(kernel.shear[k], before.shear[k]) || !untouched(kernel.rolling[k], before.rolling[k]) ||
                    !untouched(kernel.fn[k], before.fn[k]) || !untouched(kernel.fs[k], before.fs[k]) ||
                    !untouched(kernel.moment[k], before.moment[k]) || !untouched(kernel.beta[k], before.beta[k]))
                    t.mismatch(round, k, c, "declined, but its stored state changed");
                continue;
            }
            ++t.evaluated[c];
            BondOut o;
            const bool intact = evaluate_bond<true>(ss, k, o);
            if (!intact || o.u.released != 0.0 || o.u.surface != 0.0 || !untouched(scalar.beta[k], before.beta[k])) {
                t.mismatch(round, k, c, "evaluated, but evaluate_bond breaks it, releases energy or moves beta");
                continue;
            }
            const Mat2 stress_terms = outer(o.b, -o.fj);  // the bond loop's stress sum takes these
            struct Pair {
                const char* name;
                double kernel, scalar;
            };
            const Pair values[] = {
                {"beta", kernel.beta[k], scalar.beta[k]},
                {"shear", kernel.shear[k], scalar.shear[k]},
                {"rolling", kernel.rolling[k], scalar.rolling[k]},
                {"fn", kernel.fn[k], scalar.fn[k]},
                {"fs", kernel.fs[k], scalar.fs[k]},
                {"moment", kernel.moment[k], scalar.moment[k]},
                {"fx", st.fx[k], o.fj.x},
                {"fy", st.fy[k], o.fj.y},
                {"mi", st.mi[k], o.mi},
                {"mj", st.mj[k], o.mj},
                {"dissipated", st.dissipated[k], o.dissipated},
                {"sxx", st.sxx[k], stress_terms.xx},
                {"sxy", st.sxy[k], stress_terms.xy},
                {"syx", st.syx[k], stress_terms.yx},
                {"syy", st.syy[k], stress_terms.yy},
            };
            for (const auto& v : values) {
                if (same(v.kernel, v.scalar)) continue;
                std::ostringstream what;
                what.precision(17);
                what << v.name << ": kernel " << v.kernel << ", evaluate_bond " << v.scalar << " (beta "
                     << before.beta[k] << ", alpha " << before.alpha[k] << ", R " << before.radius[k] << ")";
                t.mismatch(round, k, c, what.str());
            }
        }
    }
}

Tally compare_rounds() {
    Draw d(kSeed);
    Tally t;
    for (int round = 0; round < kRounds; ++round) {
        Round r = draw_round(d);
        aim_at_strength(r, d);
        compare_round(r, round, t);
    }
    return t;
}

std::string coverage(const Tally& t) {
    std::ostringstream s;
    for (int c = 0; c < kCategories; ++c)
        s << kCategoryNames[c] << ": " << t.evaluated[c] << " evaluated, " << t.declined[c] << " declined\n";
    return s.str();
}

TEST(BondKernel, EvaluatedLanesGiveEvaluateBondsBitsAndDeclinedLanesStoreNothing) {
    const Tally t = compare_rounds();
    EXPECT_EQ(t.mismatches, 0) << t.first_mismatches;
}

TEST(BondKernel, EvaluatesEveryKindOfBondItIsMeantForAndNoOther) {
    const Tally t = compare_rounds();
    for (int c = kIntactUnbreakable; c <= kCrackedBreakable; ++c)
        EXPECT_GT(t.evaluated[c], 0) << kCategoryNames[c] << "\n" << coverage(t);
    EXPECT_EQ(t.evaluated[kOther], 0) << coverage(t);
    // Both sides of the breakable lanes' decision are seen: some are declined (a crack that grows
    // or that hypot decides, h <= 0, non-finite stresses), the others evaluated above.
    EXPECT_GT(t.declined[kIntactBreakable], 0) << coverage(t);
    EXPECT_GT(t.declined[kCrackedBreakable], 0) << coverage(t);
}

#else

TEST(BondKernel, EvaluatedLanesGiveEvaluateBondsBitsAndDeclinedLanesStoreNothing) {
    GTEST_SKIP() << "this build has no AVX-512 bond kernel (DEMBOND_AVX512 = 0): the scalar path alone runs";
}

#endif

}  // namespace
}  // namespace dembond::kernels
