// The threaded path's load balance (FastPath::balanced_cuts): the disk ranges cut again so that
// each would take the same share of the measured time, on block boundaries (kReductionBlock =
// 1024 disks), and left alone where that would not make the slowest range 3 % faster. The
// expected cuts are worked by hand in the comments. That no result depends on the cuts is
// tests/regression/test_determinism.cpp's part.
#include <gtest/gtest.h>

#include <vector>

#include "engine/fast_path.hpp"
#include "core/parallel.hpp"

namespace dembond {
namespace {

using Cuts = std::vector<std::size_t>;

TEST(Partition, BlockSizeTheCutsAreMadeOf) { ASSERT_EQ(kReductionBlock, 1024u); }

TEST(Partition, SlowRangeGivesDisksToTheFastOne) {
    // 4 s in all, 2 s each: range 0 reaches 2 s at 2/3 of its 10240 disks, 6826.7, nearest
    // block 7 (7168); modelled 3 x 7168 / 10240 = 2.1 s and 0.9 + 1 = 1.9 s, under 0.97 x 3 s
    EXPECT_EQ(FastPath::balanced_cuts({0, 10240, 20000}, {3.0, 1.0}), (Cuts{0, 7168, 20000}));
    // and the other way: range 1 (9760 disks, 3 s) reaches 1 s at 1/3 of its disks, 13493.3,
    // nearest block 13 (13312): 1 + 3 x 3072 / 9760 = 1.94 s and 3 x 6688 / 9760 = 2.06 s
    EXPECT_EQ(FastPath::balanced_cuts({0, 10240, 20000}, {1.0, 3.0}), (Cuts{0, 13312, 20000}));
}

TEST(Partition, ThreeRangesCutAtEqualShares) {
    // 6 s in all: 2 s at the end of range 1 (8192), 4 s halfway through range 2 (10240); each
    // new range models 2 s against the slowest 4 s
    EXPECT_EQ(FastPath::balanced_cuts({0, 4096, 8192, 12288}, {1.0, 1.0, 4.0}), (Cuts{0, 8192, 10240, 12288}));
}

TEST(Partition, NearlyEvenOrABlockTooCoarseStaysPut) {
    const Cuts first{0, 10240, 20000};
    // within 2 %: the cut rounds back to 10240
    EXPECT_EQ(FastPath::balanced_cuts(first, {1.0, 1.02}), first);
    // 10 % apart: the equal share is at 9774.5 disks, nearest block 10 (10240) again
    EXPECT_EQ(FastPath::balanced_cuts(first, {1.1, 1.0}), first);
    // 20 % apart: 9386.7, block 9 (9216): 1.08 s and 1.12 s, under 0.97 x 1.2 = 1.164 s
    EXPECT_EQ(FastPath::balanced_cuts(first, {1.2, 1.0}), (Cuts{0, 9216, 20000}));
    // no time measured (or a single range): nothing to go by
    EXPECT_EQ(FastPath::balanced_cuts(first, {0.0, 0.0}), first);
    EXPECT_EQ(FastPath::balanced_cuts({0, 20000}, {5.0}), (Cuts{0, 20000}));
}

TEST(Partition, MoveThatModelsNoGainIsRefused) {
    // two blocks each, 1 s and 2 s: the equal share (1.5 s) is at 2560 disks, which rounds to
    // block 3 (3072); that models 1 + 1 = 2 s and 1 s, the imbalance turned round and the
    // slowest no faster, so the cuts stay
    EXPECT_EQ(FastPath::balanced_cuts({0, 2048, 4096}, {1.0, 2.0}), (Cuts{0, 2048, 4096}));
    // 1.3 s against 1.0 s: the share falls at 9058.5 disks, block 9 (9216): 1.17 s and
    // 0.13 + 1 = 1.13 s, under 0.97 x 1.3 = 1.261 s, so it moves
    EXPECT_EQ(FastPath::balanced_cuts({0, 10240, 20000}, {1.3, 1.0}), (Cuts{0, 9216, 20000}));
}

}  // namespace
}  // namespace dembond
