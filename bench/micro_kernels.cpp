// Micro-benchmarks of the engine's kernels (issue 7): contacts, bonds, the neighbour update
// and the integration, on the two peer problems of src/bench/ at reduced size, plus whole
// steps of the fast and the reference path. Run:
//   cmake --build build/release --target dembond_microbench && build/release/bench/dembond_microbench
// items_per_second is disks (or bonds) per second of the kernel alone. Arguments: size,
// threads, then for the kernels whether the AVX-512 kernels run (1) or the scalar loops (0).
#include <benchmark/benchmark.h>

#include <utility>

#include "bench/bench.hpp"
#include "engine/fast_path.hpp"
#include "core/parallel.hpp"
#include "neighbors/neighbor_list.hpp"

namespace dembond {
namespace {

// A hex2d world of 2 n^2 disks after `steps` steps of the fast path (contacts formed, list built).
World settled_hex(int n, int steps) {
    SimulationOptions o;
    o.skin_fraction = 0.2 / 0.535;
    Simulation sim(bench::make_hex2d(n, 12345), o);
    sim.world().dt = 0.001;
    for (int s = 0; s < steps; ++s) sim.step();
    return sim.world();
}

World settled_lattice(int n, int steps) {
    SimulationOptions o;
    o.skin_fraction = 0.2;
    Simulation sim(bench::make_bonded_lattice(n, 12345), o);
    sim.world().dt = 0.002;
    for (int s = 0; s < steps; ++s) sim.step();
    return sim.world();
}

void BM_Contacts(benchmark::State& state) {
    World w = settled_hex(static_cast<int>(state.range(0)), 100);
    FastPath fast(static_cast<int>(state.range(1)), state.range(2) != 0);
    Controls c;
    std::size_t touching = 0;
    std::vector<std::uint8_t> broken;
    for (auto _ : state) {
        const ForceSums sums = fast.forces(w, c, ForcePass{w.dt, w.dt > 0.0}, broken, 1);
        touching = sums.touching;
        benchmark::DoNotOptimize(sums);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * w.disks.size()));
    state.counters["pairs_per_disk"] = double(w.pairs.size()) / double(w.disks.size());
    state.counters["contacts_per_disk"] = double(touching) / double(w.disks.size());
}
BENCHMARK(BM_Contacts)->Args({150, 1, 0})->Args({150, 1, 1})->Args({150, 2, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Bonds(benchmark::State& state) {
    World w = settled_lattice(static_cast<int>(state.range(0)), 10);
    FastPath fast(static_cast<int>(state.range(1)), state.range(2) != 0);
    w.pairs.clear();  // the bonds alone
    Controls c;
    std::vector<std::uint8_t> broken;
    for (auto _ : state) {
        const ForceSums sums = fast.forces(w, c, ForcePass{w.dt, w.dt > 0.0}, broken, 1);
        benchmark::DoNotOptimize(sums);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * w.disks.size()));
    state.counters["bonds_per_disk"] = double(w.bonds.size()) / double(w.disks.size());
}
BENCHMARK(BM_Bonds)->Args({200, 1, 0})->Args({200, 1, 1})->Args({200, 2, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_NeighborRebuild(benchmark::State& state) {
    World w = settled_hex(static_cast<int>(state.range(0)), 100);
    NeighborList list(0.2);
    ThreadPool pool(static_cast<int>(state.range(1)));
    list.set_pool(state.range(1) > 1 ? &pool : nullptr);
    list.update(w, true);
    for (auto _ : state) {
        list.update(w, true);
        benchmark::DoNotOptimize(w.pairs.i.data());
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * w.disks.size()));
}
BENCHMARK(BM_NeighborRebuild)->Args({150, 1})->Args({150, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_NeighborCheck(benchmark::State& state) {
    World w = settled_hex(static_cast<int>(state.range(0)), 100);
    NeighborList list(0.2);
    list.update(w, true);
    for (auto _ : state) benchmark::DoNotOptimize(list.update(w));
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * w.disks.size()));
}
BENCHMARK(BM_NeighborCheck)->Args({150})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Integrate(benchmark::State& state) {
    World w = settled_hex(static_cast<int>(state.range(0)), 100);
    w.dt = 1e-9;  // keep the disks where they are
    NeighborList list(0.2);
    list.update(w, true);
    FastPath fast(static_cast<int>(state.range(1)), state.range(2) != 0);
    Controls c;
    std::vector<std::uint8_t> prescribed(w.disks.size(), 0);
    for (auto _ : state) benchmark::DoNotOptimize(fast.integrate_disks(w, c, prescribed, list));
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * w.disks.size()));
}
BENCHMARK(BM_Integrate)->Args({150, 1, 0})->Args({150, 1, 1})->Args({150, 2, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

// Whole steps: hex2d and the bonded lattice (args: size, threads, reference, simd), from a
// settled world with the problem's skin.
void run_steps(benchmark::State& state, World world, double skin_fraction) {
    SimulationOptions o;
    o.skin_fraction = skin_fraction;
    o.threads = static_cast<int>(state.range(1));
    o.reference = state.range(2) != 0;
    o.simd = state.range(3) != 0;
    Simulation sim(std::move(world), o);
    for (auto _ : state) sim.step();
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * sim.world().disks.size()));
}

// the reference path, the fast path's scalar loops, its AVX-512 kernels, and those on 2 threads
void step_variants(benchmark::internal::Benchmark* b, int size) {
    b->Args({size, 1, 1, 0})->Args({size, 1, 0, 0})->Args({size, 1, 0, 1})->Args({size, 2, 0, 1});
    b->Unit(benchmark::kMillisecond)->UseRealTime();
}

void BM_StepHex2d(benchmark::State& state) {
    run_steps(state, settled_hex(static_cast<int>(state.range(0)), 100), 0.2 / 0.535);
}
BENCHMARK(BM_StepHex2d)->Apply([](benchmark::internal::Benchmark* b) { step_variants(b, 150); });

void BM_StepLattice(benchmark::State& state) {
    run_steps(state, settled_lattice(static_cast<int>(state.range(0)), 10), 0.2);
}
BENCHMARK(BM_StepLattice)->Apply([](benchmark::internal::Benchmark* b) { step_variants(b, 200); });

}  // namespace
}  // namespace dembond
