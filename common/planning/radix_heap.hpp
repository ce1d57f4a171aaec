// A radix heap (Ahuja, Mehlhorn, Orlin & Tarjan 1990) over non-negative double keys: a monotone
// priority queue, valid for Dijkstra and for A* with a consistent heuristic, where the key taken
// out never decreases. A non-negative double's bit pattern orders like the double, so keys are
// compared as uint64; bucket b holds keys whose highest bit differing from the last key taken out
// is bit b - 1. Push O(1); pop amortised O(log of the key range).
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
  // the key last taken out; pops are no longer monotone within a band. width 0: exact order.
  void clear(double width = 0.0) {
    for (auto& b : buckets_) b.clear();
    size_ = 0;
    last_ = 0;
    last_key_ = 0;
    nonempty_ = 0;
    inv_width_ = width > 0.0 ? 1.0 / width : 0.0;
  }
  // A key below the last one taken out (rounding in a heuristic) is raised to it.
  void push(double key, int32_t value) {
    uint64_t k = Bits(key);
    if (k < last_key_) k = last_key_;
    const size_t b = Bucket(Band(k));
    buckets_[b].push_back({k, value});
    if (b > 0) nonempty_ |= uint64_t{1} << (b - 1);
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
      // nonempty_ bit b - 1 marks bucket b >= 1.
      const size_t i = static_cast<size_t>(std::countr_zero(nonempty_)) + 1;
      uint64_t lo = buckets_[i][0].first;
      for (const auto& item : buckets_[i]) lo = item.first < lo ? item.first : lo;
      last_ = Band(lo);
      nonempty_ &= ~(uint64_t{1} << (i - 1));
      for (const auto& item : buckets_[i]) {
        const size_t b = Bucket(Band(item.first));
        if (b > 0 && dead(item.second)) {
          --size_;
          continue;
        }
        buckets_[b].push_back(item);
        if (b > 0) nonempty_ |= uint64_t{1} << (b - 1);
      }
      buckets_[i].clear();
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
  static uint64_t Bits(double key) {
    uint64_t k;
    std::memcpy(&k, &key, sizeof(k));
    return k;
  }
  // The ordering key: the key's bits, or its band floor(key / width).
  uint64_t Band(uint64_t k) const {
    if (inv_width_ == 0.0) return k;
    double key;
    std::memcpy(&key, &k, sizeof(key));
    return static_cast<uint64_t>(key * inv_width_);
  }
  size_t Bucket(uint64_t k) const {
    return k == last_ ? 0 : 64 - static_cast<size_t>(std::countl_zero(k ^ last_));
  }

  std::array<std::vector<std::pair<uint64_t, int32_t>>, 65> buckets_;
  size_t size_ = 0;
  uint64_t last_ = 0;      // the band (or key) of the last bucket taken apart
  uint64_t last_key_ = 0;  // the last key taken out
  double inv_width_ = 0.0;
  uint64_t nonempty_ = 0;  // bit b - 1: bucket b (>= 1) holds items
};

}  // namespace terramesh::planning
