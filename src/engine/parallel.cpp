#include "engine/parallel.hpp"

#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace dembond {

namespace {
// Polls before sleeping: about 20-50 microseconds, longer than most serial gaps of a step. Not
// longer: with another busy process on the machine a thread that polls holds a core the thread
// it waits for needs. With 30000 polls (about 1 ms) two threads ran biaxial-bonded 5-10 % faster
// on the idle machine but 3x slower beside one busy process; polls that yield the core fared
// no better (docs/performance.md).
constexpr int kSpins = 1000;

// A dispatch is late when the caller, done with its own ranges, waits longer for the others
// than it worked (the dispatch then took more than twice the caller's share, no faster than
// running it all alone) and longer than a woken thread needs on an idle machine (tens of
// microseconds): a worker that is not running for the time slice of another process. When a
// quarter of a window of dispatches is late, the caller runs the next ones alone, then tries
// the workers again. On this 2-core machine, beside a build, a lab run with 2 threads took
// 508 s of wall time for 72 s of processor time before this (docs/performance.md).
constexpr double kLateSeconds = 200e-6;
constexpr int kWindow = 32, kLateInWindow = 8, kSerialDispatches = 2048;

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#else
    std::this_thread::yield();
#endif
}
}  // namespace

ThreadPool::ThreadPool(int threads) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { worker(t); });
}

ThreadPool::~ThreadPool() {
    stop_ = true;
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    for (auto& w : workers_) w.join();
}

void ThreadPool::work(int thread) {
    const int n = threads();
    for (int r = thread; r < ranges_; r += n) {
        try {
            call_(ctx_, r);
        } catch (...) {
            if (!failed_.exchange(true)) error_ = std::current_exception();
        }
    }
}

void ThreadPool::dispatch(int ranges) {
    ranges_ = ranges;
    failed_.store(false, std::memory_order_relaxed);
    error_ = nullptr;
    pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    const auto start = std::chrono::steady_clock::now();
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    work(0);
    const auto own_done = std::chrono::steady_clock::now();
    for (int spin = 0;; ++spin) {
        const int p = pending_.load(std::memory_order_acquire);
        if (p == 0) break;
        if (spin < kSpins) relax();
        else pending_.wait(p, std::memory_order_acquire);
    }
    const auto all_done = std::chrono::steady_clock::now();
    const double own = std::chrono::duration<double>(own_done - start).count();
    const double waited = std::chrono::duration<double>(all_done - own_done).count();
    late_ += waited > own && waited > kLateSeconds ? 1 : 0;
    if (++window_ == kWindow) {
        if (late_ >= kLateInWindow) serial_left_ = kSerialDispatches;
        window_ = 0;
        late_ = 0;
    }
    if (failed_.load(std::memory_order_acquire)) std::rethrow_exception(error_);
}

void ThreadPool::worker(int thread) {
    std::uint64_t seen = 0;
    for (;;) {
        std::uint64_t g;
        for (int spin = 0; (g = generation_.load(std::memory_order_acquire)) == seen; ++spin) {
            if (spin < kSpins) relax();
            else generation_.wait(seen, std::memory_order_acquire);
        }
        seen = g;
        if (stop_) return;
        work(thread);
        if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
    }
}

}  // namespace dembond
