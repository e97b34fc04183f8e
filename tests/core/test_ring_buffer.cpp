// RingBuffer: FIFO order, overflow (overwrite vs refuse), wrap-around, no allocation.
#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "fulcrum/core/ring_buffer.hpp"
#include "fulcrum/core/sample.hpp"

namespace fulcrum::core {
namespace {

TEST(RingBuffer, FifoOrderAndWrap) {
  RingBuffer<int, 4> b;
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.capacity(), 4U);
  for (int round = 0; round < 10; ++round) {  // head walks round the storage many times
    ASSERT_EQ(b.tryPush(3 * round), Status::kOk);
    ASSERT_EQ(b.tryPush(3 * round + 1), Status::kOk);
    ASSERT_EQ(b.tryPush(3 * round + 2), Status::kOk);
    int v = -1;
    ASSERT_EQ(b.popFront(v), Status::kOk);
    EXPECT_EQ(v, 3 * round);
    ASSERT_EQ(b.popFront(v), Status::kOk);
    EXPECT_EQ(v, 3 * round + 1);
    ASSERT_EQ(b.popFront(v), Status::kOk);
    EXPECT_EQ(v, 3 * round + 2);
    EXPECT_TRUE(b.empty());
  }
}

TEST(RingBuffer, PushOverwritesOldestWhenFull) {
  RingBuffer<int, 3> b;
  EXPECT_FALSE(b.push(1));
  EXPECT_FALSE(b.push(2));
  EXPECT_FALSE(b.push(3));
  EXPECT_TRUE(b.full());
  EXPECT_TRUE(b.push(4));  // drops 1
  EXPECT_TRUE(b.push(5));  // drops 2
  EXPECT_EQ(b.size(), 3U);
  EXPECT_EQ(b.front(), 3);
  EXPECT_EQ(b.back(), 5);
  EXPECT_EQ(b[1], 4);
  EXPECT_EQ(b.fromNewest(0), 5);
  EXPECT_EQ(b.fromNewest(2), 3);
}

TEST(RingBuffer, TryPushRefusesWhenFullAndChangesNothing) {
  RingBuffer<int, 2> b;
  ASSERT_EQ(b.tryPush(7), Status::kOk);
  ASSERT_EQ(b.tryPush(8), Status::kOk);
  EXPECT_EQ(b.tryPush(9), Status::kCapacityExceeded);
  EXPECT_EQ(b.size(), 2U);
  EXPECT_EQ(b.front(), 7);
  EXPECT_EQ(b.back(), 8);
}

TEST(RingBuffer, StatusOnEmptyAndOutOfRange) {
  RingBuffer<int, 2> b;
  int v = 42;
  EXPECT_EQ(b.popFront(v), Status::kNotReady);
  EXPECT_EQ(v, 42);
  EXPECT_EQ(b.at(0, v), Status::kOutOfRange);
  b.push(1);
  EXPECT_EQ(b.at(0, v), Status::kOk);
  EXPECT_EQ(v, 1);
  EXPECT_EQ(b.at(1, v), Status::kOutOfRange);
}

TEST(RingBuffer, DropFrontAndClear) {
  RingBuffer<int, 5> b;
  for (int i = 0; i < 7; ++i) b.push(i);  // holds 2..6
  b.dropFront(2);
  EXPECT_EQ(b.size(), 3U);
  EXPECT_EQ(b.front(), 4);
  b.dropFront(10);
  EXPECT_TRUE(b.empty());
  b.push(1);
  b.clear();
  EXPECT_TRUE(b.empty());
}

TEST(RingBuffer, HoldsEigenSamplesWithoutAllocating) {
  RingBuffer<ForceSampled, 256> history;
  FULCRUM_EXPECT_NO_ALLOCATION({
    for (int i = 0; i < 1000; ++i) {
      history.push(ForceSampled{1e-3 * i, Eigen::Vector3d(i, 0.0, 0.0)});
    }
  });
  EXPECT_EQ(history.size(), 256U);
  EXPECT_DOUBLE_EQ(history.front().value.x(), 744.0);
  EXPECT_DOUBLE_EQ(history.back().value.x(), 999.0);
  ForceSampled s{0.0, Eigen::Vector3d::Zero()};
  FULCRUM_EXPECT_NO_ALLOCATION({
    (void)history.popFront(s);
    (void)history.tryPush(s);
  });
  EXPECT_DOUBLE_EQ(history.back().value.x(), 744.0);
}

}  // namespace
}  // namespace fulcrum::core
