// A radix heap (Ahuja, Mehlhorn, Orlin & Tarjan 1990) over non-negative double keys: a monotone
// priority queue, valid for Dijkstra and for A* with a consistent heuristic, where the key taken
// out never decreases. A non-negative double's bit pattern orders like the double, so keys are
// compared as uint64. The buckets are by 8-bit digits, as in the paper's multi-level radix heaps:
// bucket 0 holds the keys equal to the last one taken out (`last_`); bucket 1 + 256 l + d the keys
// whose highest digit differing from last_ is digit l, where theirs is d. A bucket's keys are
// below those of every later bucket, and taking the lowest bucket apart (relative to its
// smallest key) sends its items only to earlier buckets, the others staying valid; an item is
// moved at most once per digit (8 times), about once or twice in practice, against ~5 times with
// one bit a level (measured: A* 2.0-2.1x Boost's with one bit, 2.2-2.3x with 8-bit digits; 6-bit
// digits in between, 4-bit ones less). Push O(1); pop amortised O(digits).
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace terramesh::planning {

class RadixHeap {
 public:
  bool empty() const { return size_ == 0; }
  size_t size() const { return size_; }
  // Empties the heap. width > 0: Dinitz's rule (1978) for Dijkstra when every move costs at least
  // `width` — a key within `width` of the smallest in the queue is final, so the heap orders keys
  // only by floor(key / width) and returns the items of the lowest band in any order (fewer
  // moves: the items of a band are not sorted). Each push must then be at least `width` above
  // the key last taken out; pops are no longer monotone within a band. width 0: exact order; so is
  // a width under kMinWidth, whose bands would overflow 64 bits long before the keys do.
  void clear(double width = 0.0) {
    for (auto& b : buckets_) b.clear();
    size_ = 0;
    last_ = 0;
    last_key_ = 0;
    nonempty_.fill(0);
    inv_width_ = width >= kMinWidth ? 1.0 / width : 0.0;
  }
  // A key below the last one taken out (rounding in a heuristic) is raised to it.
  void push(double key, int32_t value) {
    uint64_t k = Bits(key);
    if (k < last_key_) k = last_key_;
    Put(k, value);
    ++size_;
  }
  // Removes a minimum; returns its key and value.
  std::pair<double, int32_t> pop() {
    return pop([](int32_t) { return false; });
  }
  // The same, dropping on the way the items dead(value) says are no longer wanted (lazy
  // deletion's stale entries: a search passes "the face is settled"), as they are moved from a
  // bucket taken apart, so that they are not moved again. An item is not dropped when it lands in
  // bucket 0, so a minimum is always there to take; a dead one may still be returned.
  template <class Dead>
  std::pair<double, int32_t> pop(Dead&& dead) {
    if (buckets_[0].empty()) {
      // The lowest non-empty bucket (bit b of nonempty_: bucket b may hold items; bucket 0's bit
      // is not kept, it is tested by emptiness) is spread relative to its smallest key.
      size_t w = 0;
      uint64_t bits = nonempty_[0] & ~uint64_t{1};
      while (bits == 0) bits = nonempty_[++w];
      const size_t i = w * 64 + static_cast<size_t>(std::countr_zero(bits));
      nonempty_[w] &= ~(uint64_t{1} << (i & 63));
      auto& from = buckets_[i];
      uint64_t lo = from[0].first;
      for (const auto& item : from) lo = item.first < lo ? item.first : lo;
      last_ = Band(lo);
      for (const auto& item : from) {
        const size_t b = Bucket(Band(item.first));
        if (b > 0 && dead(item.second)) {
          --size_;
          continue;
        }
        buckets_[b].push_back(item);
        nonempty_[b >> 6] |= uint64_t{1} << (b & 63);
      }
      from.clear();
    }
    const auto item = buckets_[0].back();
    buckets_[0].pop_back();
    --size_;
    last_key_ = item.first;
    double key;
    std::memcpy(&key, &item.first, sizeof(key));
    return {key, item.second};
  }
  size_t MemoryBytes() const {
    size_t n = 0;
    for (const auto& b : buckets_) n += b.capacity() * sizeof(b[0]);
    return n;
  }

 private:
  static constexpr int kDigit = 8;           // bits a digit
  static constexpr double kMinWidth = 1e-9;  // keys up to ~1.8e10 band without overflow
  static constexpr int kLevels = (64 + kDigit - 1) / kDigit;
  static constexpr size_t kBuckets = 1 + static_cast<size_t>(kLevels) * (size_t{1} << kDigit);

  static uint64_t Bits(double key) {
    uint64_t k;
    std::memcpy(&k, &key, sizeof(k));
    return k;
  }
  uint64_t Band(uint64_t k) const {
    if (inv_width_ == 0.0) return k;
    double key;
    std::memcpy(&key, &k, sizeof(key));
    return static_cast<uint64_t>(key * inv_width_);
  }
  // 0: equal to last_; else 1 + level * 2^d + digit, level = the highest digit where k differs
  // from last_, digit = k's digit there (greater than last_'s).
  size_t Bucket(uint64_t k) const {
    const uint64_t x = k ^ last_;
    if (x == 0) return 0;
    const int level = (63 - std::countl_zero(x)) / kDigit;
    const auto digit = static_cast<size_t>((k >> (level * kDigit)) & ((uint64_t{1} << kDigit) - 1));
    return 1 + (static_cast<size_t>(level) << kDigit) + digit;
  }
  void Put(uint64_t k, int32_t value) {
    const size_t b = Bucket(Band(k));
    buckets_[b].push_back({k, value});
    nonempty_[b >> 6] |= uint64_t{1} << (b & 63);
  }

  std::array<std::vector<std::pair<uint64_t, int32_t>>, kBuckets> buckets_;
  size_t size_ = 0;
  uint64_t last_ = 0;      // the band (or key) of the last bucket taken apart
  uint64_t last_key_ = 0;  // the last key taken out
  double inv_width_ = 0.0;
  std::array<uint64_t, (kBuckets + 63) / 64 + 1> nonempty_{};  // + 1: the scan's end
};

}  // namespace terramesh::planning
