// The stand-ins for the AVX-512 kernels in a build without them (engine/simd.hpp): each takes
// no item, so that the scalar loops do all; the compiler removes the calls.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/fast/bonds.hpp"
#include "engine/fast/contacts.hpp"
#include "engine/kernels.hpp"

namespace dembond::simd {

inline constexpr bool kAvailable = false;

// fast/integration_avx512.hpp
template <bool kPlain, CellKind K, bool kTrack>
class IntegrateGroups {
public:
    explicit IntegrateGroups(const kernels::IntegrateArgs&) {}
    void start_block(std::size_t) {}
    bool take(const kernels::IntegrateArgs&, std::size_t, std::size_t, kernels::IntegrateOut&, double&) {
        return false;
    }
    void finish(kernels::IntegrateOut&) const {}
};

// fast/contacts_avx512.hpp
template <bool kEnergy, CellKind K, class Law>
bool contact_range(const kernels::ContactSetup&, std::size_t, std::size_t, std::size_t, double*, Vec2*, double*,
                   fast::PairAccumulator&, std::size_t&) {
    return false;
}

// fast/bonds_avx512.hpp
struct BondLanes {};
inline void fill_bond_lanes(BondLanes&, const std::vector<BondMaterial>&, const std::vector<kernels::MaterialFlags>&) {}
inline bool own_bond_chunk(fast::BondRange&, const BondLanes&, std::size_t, fast::DeclinedBonds&, std::size_t,
                           std::size_t) {
    return false;
}

// servo_plant_avx512.hpp
inline std::size_t keep_touching_terms(double*, double*, double*, double*, std::size_t, std::size_t&) { return 0; }
template <class Scalar>
std::size_t plant_pair_terms(const World&, std::size_t lo, std::size_t, double*, double*, double*, double*, Scalar&&) {
    return lo;
}
template <class Scalar>
std::size_t plant_bond_terms(const World&, const std::vector<std::uint8_t>&, std::size_t lo, std::size_t, double*,
                             double*, double*, double*, Scalar&&) {
    return lo;
}

}  // namespace dembond::simd
