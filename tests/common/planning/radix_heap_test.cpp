// The radix heap against a sorted oracle on monotone workloads (every key pushed is at least the
// last one taken out, as in Dijkstra and A* with a consistent heuristic), and its dropping of
// items a caller declares dead while they are moved.
#include "common/planning/radix_heap.hpp"

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace terramesh::planning {
namespace {

// A monotone workload: keys last + an offset drawn from spreads of very different scales (ties,
// near-ties in the low mantissa bits, large jumps), the values distinct.
TEST(RadixHeap, PopsInKeyOrderOnMonotoneWorkloads) {
  std::mt19937_64 rng(11);
  for (double spread : {0.0, 1e-12, 1e-3, 1.0, 1e6}) {
    RadixHeap heap;
    std::multiset<std::pair<double, int32_t>> oracle;
    std::uniform_real_distribution<double> offset(0.0, spread);
    std::uniform_int_distribution<int> pushes(0, 4);
    double last = 0.0;
    int32_t next = 0;
    for (int step = 0; step < 20000; ++step) {
      for (int p = pushes(rng); p > 0; --p) {
        const double key = last + offset(rng);
        heap.push(key, next);
        oracle.insert({key, next});
        ++next;
      }
      if (oracle.empty()) continue;
      ASSERT_EQ(heap.size(), oracle.size());
      const auto [key, value] = heap.pop();
      // Ties may come out in any order: the key must be the smallest, the value one with it.
      ASSERT_EQ(key, oracle.begin()->first) << "spread " << spread << " step " << step;
      const auto it = oracle.find({key, value});
      ASSERT_NE(it, oracle.end()) << "popped value " << value << " with key " << key;
      oracle.erase(it);
      last = key;
    }
  }
}

TEST(RadixHeap, KeysBelowTheLastTakenOutAreRaisedToIt) {
  RadixHeap heap;
  heap.push(5.0, 1);
  heap.push(7.0, 2);
  EXPECT_EQ(heap.pop().first, 5.0);
  heap.push(4.999999, 3);  // a heuristic's rounding
  const auto [key, value] = heap.pop();
  EXPECT_EQ(key, 5.0);
  EXPECT_EQ(value, 3);
  EXPECT_EQ(heap.pop().first, 7.0);
  EXPECT_TRUE(heap.empty());
}

// Lazy deletion's use: each value pushed several times with decreasing keys; once a value is
// taken out, the rest of its items are dead. Every value is taken out once, first at its
// smallest key, in key order, and the dead items dropped on the way are not returned again.
TEST(RadixHeap, DropsDeadItemsWhileKeepingTheOrderOfTheLiveOnes) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> key(0.0, 100.0);
  RadixHeap heap;
  constexpr int32_t kValues = 3000;
  std::vector<double> best(kValues, 1e300);
  for (int32_t v = 0; v < kValues; ++v) {
    for (int copy = 0; copy < 3; ++copy) {
      const double k = key(rng);
      heap.push(k, v);
      best[static_cast<size_t>(v)] = std::min(best[static_cast<size_t>(v)], k);
    }
  }
  std::vector<char> taken(kValues, 0);
  auto dead = [&](int32_t v) { return taken[static_cast<size_t>(v)] != 0; };
  std::vector<double> keys;
  size_t returned_dead = 0;
  while (!heap.empty()) {
    const auto [k, v] = heap.pop(dead);
    if (taken[static_cast<size_t>(v)]) {
      ++returned_dead;
      continue;
    }
    taken[static_cast<size_t>(v)] = 1;
    EXPECT_EQ(k, best[static_cast<size_t>(v)]) << "value " << v << " not at its smallest key";
    keys.push_back(k);
  }
  EXPECT_EQ(keys.size(), static_cast<size_t>(kValues));
  EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
  // Of the 6000 dead items most are dropped while moved, not returned.
  EXPECT_LT(returned_dead, static_cast<size_t>(kValues));
}

// Dinitz's bands (clear(width)): with every push at least `width` above the key last taken out,
// the heap returns whole bands in order, each band's items in any order.
TEST(RadixHeap, BandsComeOutInOrderWhenEveryPushIsAWidthAbove) {
  std::mt19937_64 rng(9);
  constexpr double kWidth = 0.25;
  std::uniform_real_distribution<double> step(kWidth, 4.0 * kWidth);
  RadixHeap heap;
  heap.clear(kWidth);
  std::multiset<double> oracle;
  heap.push(0.0, 0);
  oracle.insert(0.0);
  int64_t band = -1;
  size_t popped = 0, out_of_order = 0;
  double previous = -1.0;
  while (!heap.empty() && popped < 50000) {
    const auto [key, value] = heap.pop();
    ++popped;
    const auto b = static_cast<int64_t>(key / kWidth);
    // Every key left is in this band or later; the smallest left is not below this band.
    EXPECT_GE(b, band) << "key " << key << " after band " << band;
    EXPECT_EQ(static_cast<int64_t>(*oracle.begin() / kWidth), b);
    oracle.erase(oracle.find(key));
    band = b;
    if (key < previous) ++out_of_order;
    previous = key;
    for (int c = rng() % 4 == 0 ? 2 : 1; c > 0; --c) {
      const double k = key + step(rng);
      heap.push(k, value + 1);
      oracle.insert(k);
    }
  }
  EXPECT_GT(popped, 1000u);
  // The bands are not sorted inside (the point of them): some keys come out below the previous.
  EXPECT_GT(out_of_order, 0u);
}

// A width too small to band (its bands would overflow) leaves the heap exact.
TEST(RadixHeap, AWidthTooSmallToBandKeepsTheExactOrder) {
  RadixHeap heap;
  heap.clear(1e-300);
  const double keys[] = {3.5, 1e9, 2.25, 7.0, 2.25 + 1e-12, 1e10};
  for (int i = 0; i < 6; ++i) heap.push(keys[i], i);
  std::vector<double> out;
  while (!heap.empty()) out.push_back(heap.pop().first);
  EXPECT_EQ(out, (std::vector<double>{2.25, 2.25 + 1e-12, 3.5, 7.0, 1e9, 1e10}));
}

}  // namespace
}  // namespace terramesh::planning
