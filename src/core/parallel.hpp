// The one way the engine runs work on several threads: a fixed number of ranges, each
// processed whole by one thread, so that what a range computes never depends on how many
// threads there are. Results are bit-identical for any thread count as long as every range
// writes only its own outputs and every sum across ranges is taken afterwards, in range
// order (docs/performance.md, "Determinism").
//
// The pool's workers wait for work by spinning briefly, then sleeping on the futex of an
// atomic: the step hands out work a few times per step, and on a machine shared with other
// jobs a worker that only spins (OpenMP's default) steals the core that a descheduled
// partner needs, which made two threads slower than one here.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <thread>
#include <type_traits>
#include <vector>

namespace dembond {

/// Sums over disks, pairs and bonds (stresses, dissipated energies) are taken in blocks of
/// this many items: a partial sum per block in item order, then the block sums in block
/// order. Contact pairs belong to the block of their first disk (the servo's plant, a sum
/// over pairs and then bonds, blocks them by item number instead). Ranges of work begin at
/// block boundaries, so the serial reference path and the threaded path add the same numbers
/// in the same order, whatever the number of threads. (Up to one block, as in every small
/// test, this is the plain sequential sum.)
inline constexpr std::size_t kReductionBlock = 1024;

class ThreadPool {
public:
    /// A pool of `threads` threads: the caller's and threads - 1 workers.
    explicit ThreadPool(int threads);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int threads() const { return static_cast<int>(workers_.size()) + 1; }
    /// Whether the calling thread runs every range alone for now (late workers; for tests).
    bool serial_for_now() const { return serial_left_ > 0; }
    /// For tests: each worker waits this long before its ranges, as a worker does that another
    /// process keeps off its core.
    void delay_workers(double seconds) { worker_delay_ = seconds; }

    /// Calls f(r) for r = 0 .. ranges-1, range r on thread r % threads(), and returns when
    /// all are done (rethrowing the first exception of a range, if any). While the workers
    /// keep arriving late (a machine with more busy threads than cores: see dispatch), the
    /// calling thread runs every range itself for a while; no result depends on which thread
    /// runs a range.
    template <class F>
    void run(int ranges, F&& f) {
        if (workers_.empty() || ranges <= 1 || serial_left_ > 0) {
            if (serial_left_ > 0 && ranges > 1) --serial_left_;
            for (int r = 0; r < ranges; ++r) f(r);
            return;
        }
        using Fn = std::remove_reference_t<F>;
        call_ = [](void* ctx, int r) { (*static_cast<Fn*>(ctx))(r); };
        ctx_ = const_cast<void*>(static_cast<const void*>(&f));
        dispatch(ranges);
    }

private:
    void dispatch(int ranges);
    void work(int thread);
    void worker(int thread);

    std::vector<std::thread> workers_;
    void (*call_)(void*, int) = nullptr;
    void* ctx_ = nullptr;
    int ranges_ = 0;
    bool stop_ = false;
    std::atomic<std::uint64_t> generation_{0};
    std::atomic<int> pending_{0};
    std::exception_ptr error_;
    std::atomic<bool> failed_{false};
    // late workers (dispatch): each worker's time in its ranges at the last dispatch, the
    // dispatches of the present window and the late ones among them, and how many dispatches
    // the calling thread still runs alone
    std::vector<double> worker_seconds_;
    double worker_delay_ = 0.0;
    int window_ = 0, late_ = 0, serial_left_ = 0;
};

/// Calls f(r) for r = 0 .. ranges-1 on the pool (or inline without one).
template <class F>
void parallel_ranges(ThreadPool* pool, int ranges, F&& f) {
    if (!pool) {
        for (int r = 0; r < ranges; ++r) f(r);
        return;
    }
    pool->run(ranges, f);
}

/// Start of range r when `count` items are split into `ranges` near-equal ranges whose
/// boundaries are multiples of `align` (the last range takes the rest).
inline std::size_t range_start(std::size_t count, int ranges, int r, std::size_t align = 1) {
    if (r <= 0) return 0;
    if (r >= ranges) return count;
    const std::size_t blocks = (count + align - 1) / align;
    return std::min(count, blocks * static_cast<std::size_t>(r) / static_cast<std::size_t>(ranges) * align);
}

}  // namespace dembond
