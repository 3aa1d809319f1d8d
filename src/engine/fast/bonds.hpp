// One range's bond loop (FastPath::own_bonds, bonds.cpp, and the AVX-512 kernel's
// bonds_avx512.hpp): each bond as ReferencePath::bond_forces evaluates it, its force added to
// the range's disks or stored for the gather by disk, the sums in the serial loop's blocks,
// the releases and breaks in bond order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dembond/world.hpp"
#include "engine/fast/common.hpp"
#include "engine/fast/records.hpp"
#include "engine/kernels.hpp"

namespace dembond::fast {

// The bond sums' blocks (reference_path.cpp): a new partial sum where the first disk's block
// changes or the bond index reaches a multiple of kReductionBlock.
struct BondPartials {
    std::vector<BondPartial>* out = nullptr;
    BondPartial current;
    std::size_t disk_block = static_cast<std::size_t>(-1);
    bool open = false;
    void at(std::size_t k, std::int32_t i) {
        const std::size_t db = static_cast<std::size_t>(i) / B;
        if (!open || k % B == 0 || db != disk_block) {
            if (open) out->push_back(current);
            current = BondPartial{};
            disk_block = db;
            open = true;
        }
    }
    void finish() {
        if (open) out->push_back(current);
        open = false;
    }
};

// The disk whose force and moment a range's bond loop holds in registers: the bonds are
// sorted by first disk i and have j > i, so no other bond of the range touches them meanwhile.
struct HeldDisk {
    std::int32_t disk = -1;
    Vec2 f;
    double m = 0.0;
};

// The bonds of a chunk that the bond kernel declined and whose law may grow a crack: their
// kinematics, kept for the bond-order loop, and their laws, run together (bonds_avx512.hpp).
struct DeclinedBonds {
    std::vector<kernels::BondStepInput> steps;
    BondBatch batch;
};

// A range's bond loop: its outputs (the range's entries of FastPath's per-range arrays) and
// what it holds between bonds.
struct BondRange {
    kernels::BondSetup b;  // a local copy: nothing the loop stores can alias it
    Vec2* force;
    double* moment;
    std::uint8_t* broken;  // per bond: broke in this evaluation
    std::int64_t step;
    double time;
    std::size_t disk_end;  // scatter: the range owns the disks below it
    bool scatter;          // forces added to the disks; else stored in records
    BondForce* records;
    std::vector<Released>& released;
    std::vector<BreakRecord>& breaks;
    BondPartials partials;
    HeldDisk held;
    kernels::BondOut o;
    std::size_t nbroken = 0;

    // bond k's force on j and its moments on i and j, to the disks or its record
    void apply(std::size_t k, std::int32_t i, std::int32_t j, Vec2 fj, double mi, double mj) {
        if (scatter) {
            if (i != held.disk) {
                if (held.disk >= 0) {
                    force[held.disk] = held.f;
                    moment[held.disk] = held.m;
                }
                held = HeldDisk{i, force[i], moment[i]};
            }
            if (static_cast<std::size_t>(j) < disk_end) {
                force[j] += fj;
                moment[j] += mj;
            }
            held.f -= fj;
            held.m += mi;
        } else {
            records[k] = BondForce{fj, mi, mj};
        }
    }
    // bond k through evaluate_bond (with its step and update when BondBatch made them)
    void evaluate(std::size_t k, const kernels::BondStepInput* given_step, const BondUpdate* given) {
        const std::int32_t i = b.i[k], j = b.j[k];
        partials.at(k, i);
        const bool intact = kernels::evaluate_bond<true>(b, k, o, given_step, given);
        if (o.u.released != 0.0 || o.u.surface != 0.0) released.push_back({o.u.released, o.u.surface});
        if (!intact) {
            broken[k] = 1;
            ++nbroken;
            breaks.push_back(BreakRecord{step + 1, time + b.dt, i, j, b.cell.wrap(o.mid), o.u.mode});
            return;
        }
        partials.current.dissipated += o.dissipated;
        partials.current.stress += outer(o.b, -o.fj);
        apply(k, i, j, o.fj, o.mi, o.mj);
    }
    // the held disk stored, the last block sum closed
    void finish() {
        if (held.disk >= 0) {
            force[held.disk] = held.f;
            moment[held.disk] = held.m;
        }
        partials.finish();
    }
};

}  // namespace dembond::fast
