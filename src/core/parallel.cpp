#include "core/parallel.hpp"

#include <algorithm>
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

// A dispatch is late when a worker finished later than its own work explains (it started
// late: not running, for the time slice of another process) by more than the caller's own
// work (so running it all alone would have been no slower) and by more than 1 ms (a sleeping
// worker woken on this virtual machine sometimes takes a few hundred microseconds; a time
// slice is milliseconds). When a quarter of a window of dispatches is late, the caller runs
// the next ones alone, then tries the workers again. On this 2-core machine, beside a build, a
// lab run with 2 threads took 508 s of wall time for 72 s of processor time before this
// (docs/performance.md).
constexpr double kLateSeconds = 1e-3;
constexpr int kWindow = 32, kLateInWindow = 8, kSerialDispatches = 2048;

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#else
    std::this_thread::yield();
#endif
}
}  // namespace

ThreadPool::ThreadPool(int threads) : worker_seconds_(static_cast<std::size_t>(std::max(threads - 1, 0)), 0.0) {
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
    double worked = 0.0;  // the longest worker's own work
    for (const double s : worker_seconds_) worked = std::max(worked, s);
    const double delay = std::chrono::duration<double>(all_done - start).count() - worked;
    late_ += delay > own && delay > kLateSeconds ? 1 : 0;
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
        if (worker_delay_ > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(worker_delay_));
        const auto start = std::chrono::steady_clock::now();
        work(thread);
        // read by dispatch after the count below reaches 0 (its acquire)
        worker_seconds_[static_cast<std::size_t>(thread - 1)] =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) pending_.notify_one();
    }
}

}  // namespace dembond
