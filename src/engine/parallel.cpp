#include "engine/parallel.hpp"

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
    generation_.fetch_add(1, std::memory_order_release);
    generation_.notify_all();
    work(0);
    for (int spin = 0;; ++spin) {
        const int p = pending_.load(std::memory_order_acquire);
        if (p == 0) break;
        if (spin < kSpins) relax();
        else pending_.wait(p, std::memory_order_acquire);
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
