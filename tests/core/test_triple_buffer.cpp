// TripleBuffer: the reader sees the newest published value, never a torn one, under a racing writer.
#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "fulcrum/core/triple_buffer.hpp"

namespace fulcrum::core {
namespace {

struct Pair {
  long a = 0, b = 0;  // the writer keeps b == −a: a torn read breaks it
};

TEST(TripleBuffer, NewestValueWins) {
  TripleBuffer<int> tb(0);
  EXPECT_EQ(tb.read(), 0);
  tb.back() = 1;
  tb.publish();
  tb.back() = 2;
  tb.publish();
  EXPECT_TRUE(tb.fresh());
  EXPECT_EQ(tb.read(), 2);
  EXPECT_FALSE(tb.fresh());
  EXPECT_EQ(tb.read(), 2);  // nothing new: the same value again
  tb.back() = 3;
  tb.publish();
  EXPECT_EQ(tb.read(), 3);
}

TEST(TripleBuffer, ConcurrentReadsAreNeverTornAndNeverGoBack) {
  TripleBuffer<Pair> tb(Pair{});
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (long k = 1; k <= 200000; ++k) {
      tb.back() = Pair{k, -k};
      tb.publish();
    }
    done = true;
  });
  long last = 0, torn = 0, backwards = 0;
  while (!done.load()) {
    const Pair& p = tb.read();
    torn += p.a != -p.b ? 1 : 0;
    backwards += p.a < last ? 1 : 0;
    last = p.a;
  }
  writer.join();
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_EQ(tb.read().a, 200000);
}

}  // namespace
}  // namespace fulcrum::core
