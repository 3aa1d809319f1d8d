// The accumulation of a range's touching pairs (contacts.cpp, and the AVX-512 kernel's
// contacts_avx512.hpp): the force and moment of the current first disk held in registers, the
// sums per block of first disks.
#pragma once

#include <cstddef>
#include <cstdint>

#include "dembond/vec2.hpp"
#include "engine/fast/common.hpp"

namespace dembond::fast {

struct RangeSums {
    Mat2 stress;
    double dissipated = 0.0, friction = 0.0;
};

// The accumulation of a range's touching pairs, in pair order: the force and moment of the
// current first disk held in registers, the sums per block of first disks.
struct PairAccumulator {
    PairAccumulator(Vec2* f, double* m, Mat2* bs, double* bd, double* bf)
        : force(f), moment(m), block_stress(bs), block_dissipated(bd), block_friction(bf) {}
    Vec2* __restrict force;
    double* __restrict moment;
    Mat2* block_stress;
    double* block_dissipated;
    double* block_friction;
    std::int32_t current = -1;  // the disk whose force and moment are held in fi, mi
    Vec2 fi;
    double mi = 0.0;
    std::size_t block = 0;
    bool have_block = false;
    RangeSums sums;

    void flush_block() {
        block_stress[block] = sums.stress;
        block_dissipated[block] = sums.dissipated;
        block_friction[block] = sums.friction;
        sums = RangeSums{};
    }
    // before a pair whose first disk is i
    void first_disk(std::int32_t i) {
        if (i == current) return;
        if (current >= 0) {
            force[current] = fi;
            moment[current] = mi;
        }
        current = i;
        fi = force[i];
        mi = moment[i];
        const std::size_t bi = static_cast<std::size_t>(i) / B;
        if (!have_block || bi != block) {
            if (have_block) flush_block();
            block = bi;
            have_block = true;
        }
    }
    void finish() {
        if (current >= 0) {
            force[current] = fi;
            moment[current] = mi;
        }
        if (have_block) flush_block();
    }
};

// The pairs [k0, k1) owned by a range whose disks end at disk_end: forces on both disks (on
// the second only if the range owns it), histories, and the block sums. The AVX-512 kernels

}  // namespace dembond::fast
