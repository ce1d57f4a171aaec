// Shadow filtering (docs/terrain.md §Shadow filtering, docs/bench/terrain.md): the paper's filters
// fused into the export against the default (+ the raster discontinuity test), on the same
// Delaunay faces of the 50k- and 1M-point scans. per_100k is the time per 100k triangles.
#include <benchmark/benchmark.h>

#include "tests/bench/terrain/bench_data.hpp"

namespace terramesh::terrain::bench {
namespace {

struct ShadowInput {
  const Scan* scan;
  std::vector<Face> faces;
  std::vector<double> range;
  ShadowThresholds thresholds;
};

const ShadowInput& InputFor(int64_t arg) {
  auto make = [](const Scan& scan) {
    ShadowInput in{&scan, TriangulateScan(scan).value().faces, {}, {}};
    in.range.resize(scan.size());
    double rmax = 0.0;
    for (size_t i = 0; i < scan.size(); ++i) {
      in.range[i] = scan.points_scanner[i].norm();
      rmax = std::max(rmax, in.range[i]);
    }
    in.thresholds = ResolveShadowThresholds({}, scan.grid, rmax).value();
    return in;
  };
  if (arg >= 500000) {
    static const ShadowInput big = make(Scan1M());
    return big;
  }
  static const ShadowInput small = make(Scan50k());
  return small;
}

void Counters(benchmark::State& state, size_t faces) {
  state.counters["triangles"] = static_cast<double>(faces);
  state.counters["per_100k"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(faces) / 1e5,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The paper's CV + perimeter, fused into the export (the baseline of this file).
void BM_ShadowPaperFused(benchmark::State& state) {
  const ShadowInput& in = InputFor(state.range(0));
  std::vector<Face> kept;
  kept.reserve(in.faces.size());
  for (auto _ : state) {
    kept.clear();
    auto c = FilterShadows(in.scan->points_scanner, in.range, in.faces, in.thresholds, kept);
    benchmark::DoNotOptimize(c);
  }
  Counters(state, in.faces.size());
}
BENCHMARK(BM_ShadowPaperFused)->Arg(50000)->Arg(1000000)->Unit(benchmark::kMillisecond);

// With the raster test (--raster-filter): the per-point raster pass plus the fused CV +
// perimeter + raster face pass.
void BM_ShadowRasterFused(benchmark::State& state) {
  const ShadowInput& in = InputFor(state.range(0));
  const Scan& s = *in.scan;
  std::vector<Face> kept;
  kept.reserve(in.faces.size());
  for (auto _ : state) {
    kept.clear();
    const auto disc = RasterDiscontinuities(in.range, s.row, s.col, s.grid, {});
    auto c = FilterShadows(s.points_scanner, in.range, s.row, s.col, disc, in.faces, in.thresholds,
                           kept);
    benchmark::DoNotOptimize(c);
  }
  Counters(state, in.faces.size());
}
BENCHMARK(BM_ShadowRasterFused)->Arg(50000)->Arg(1000000)->Unit(benchmark::kMillisecond);

// The per-point raster pass alone (what the default adds before the face pass).
void BM_ShadowRasterPass(benchmark::State& state) {
  const ShadowInput& in = InputFor(state.range(0));
  const Scan& s = *in.scan;
  for (auto _ : state) {
    auto disc = RasterDiscontinuities(in.range, s.row, s.col, s.grid, {});
    benchmark::DoNotOptimize(disc);
  }
  Counters(state, in.faces.size());
}
BENCHMARK(BM_ShadowRasterPass)->Arg(50000)->Arg(1000000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace terramesh::terrain::bench
