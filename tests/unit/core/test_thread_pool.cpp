// The threads' pool (src/core/parallel.hpp): every range runs once per call, an exception
// of a range reaches the caller, and when the workers keep arriving late (here made to wait
// before their ranges, as a worker does that another process keeps off its core) the calling
// thread runs the ranges alone for a while, each still once.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/parallel.hpp"

namespace dembond {
namespace {

TEST(ThreadPool, EveryRangeRunsOnceAndErrorsReachTheCaller) {
    ThreadPool pool(3);
    for (int ranges : {1, 2, 3, 7}) {
        std::vector<int> count(static_cast<std::size_t>(ranges), 0);
        pool.run(ranges, [&](int r) { ++count[static_cast<std::size_t>(r)]; });
        for (int r = 0; r < ranges; ++r) EXPECT_EQ(count[static_cast<std::size_t>(r)], 1) << ranges << " ranges, range " << r;
    }
    EXPECT_THROW(pool.run(3, [](int r) {
        if (r == 2) throw std::runtime_error("range 2");
    }),
                 std::runtime_error);
    EXPECT_FALSE(pool.serial_for_now());
}

TEST(ThreadPool, LateWorkersLeaveTheRangesToTheCaller) {
    ThreadPool pool(2);
    const std::thread::id caller = std::this_thread::get_id();
    // (That long ranges are not lateness is not asserted: on a crowded machine, such as ctest
    // running two suites on two cores, a worker really is late, and the pool is right to
    // leave it out; the test would fail there.)
    // the worker starts 3 ms late, the ranges take nothing: every dispatch is late
    pool.delay_workers(3e-3);
    int dispatches = 0;
    while (!pool.serial_for_now() && dispatches < 200) {
        pool.run(2, [](int) {});
        ++dispatches;
    }
    ASSERT_TRUE(pool.serial_for_now()) << "after " << dispatches << " late dispatches";
    EXPECT_LE(dispatches, 32) << "a window of 32 dispatches decides";
    // now the caller runs both ranges, each once
    std::vector<std::thread::id> ran_on(2);
    std::vector<int> count(2, 0);
    pool.run(2, [&](int r) {
        ran_on[static_cast<std::size_t>(r)] = std::this_thread::get_id();
        ++count[static_cast<std::size_t>(r)];
    });
    EXPECT_EQ(count, (std::vector<int>{1, 1}));
    EXPECT_EQ(ran_on[0], caller);
    EXPECT_EQ(ran_on[1], caller);
}

}  // namespace
}  // namespace dembond
