// Opt-in data parallelism for independent per-item loops (STYLE.md habit 9): the items are split
// into `threads` contiguous chunks; each item's result depends only on its index, so the output is
// the same as the serial loop's. Sums over items use fixed blocks (icp.cpp, BlockReduce) for the
// same reason. With OpenMP (GCC's libgomp, a persistent pool) the chunks are a static schedule;
// without it (the clang fuzz build) each call starts its own threads.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

namespace terramesh::registration {

template <class Fn>
void ParallelFor(size_t n, int threads, Fn&& fn) {
  const int t = std::clamp(threads, 1, 64);
  if (t == 1 || n < 2) {
    for (size_t i = 0; i < n; ++i) fn(i);
    return;
  }
#ifdef _OPENMP
  const int64_t count = static_cast<int64_t>(n);
#pragma omp parallel for num_threads(t) schedule(static)
  for (int64_t i = 0; i < count; ++i) fn(static_cast<size_t>(i));
#else
  const size_t chunks = std::min(n, static_cast<size_t>(t));
  const size_t chunk = (n + chunks - 1) / chunks;
  std::vector<std::thread> pool;
  pool.reserve(chunks);
  for (size_t c = 0; c < chunks; ++c) {
    const size_t begin = c * chunk;
    const size_t end = std::min(n, begin + chunk);
    if (begin >= end) break;
    pool.emplace_back([begin, end, &fn] {
      for (size_t i = begin; i < end; ++i) fn(i);
    });
  }
  for (auto& th : pool) th.join();
#endif
}

}  // namespace terramesh::registration
