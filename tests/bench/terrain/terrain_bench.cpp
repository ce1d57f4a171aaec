// Terrain benchmarks (docs/bench/terrain.md): meshing vs CGAL range insertion and the lifted
// hull, shadow filtering, decimation, the whole pipeline. Compare ratios within one run.
// Comparisons against meshoptimizer and CGAL's Surface_mesh_simplification are in
// comparisons.cpp (TERRAMESH_BUILD_COMPARISONS).
#include <benchmark/benchmark.h>

#include "common/core/spherical.hpp"
#include "tests/bench/terrain/bench_data.hpp"

namespace terramesh::terrain::bench {
namespace {

const Scan& ScanFor(int64_t arg) { return arg >= 500000 ? Scan1M() : Scan50k(); }

void BM_MeshRasterFlip(benchmark::State& state) {
  const Scan& scan = ScanFor(state.range(0));
  const auto angles = ScanAngles(scan);
  int64_t flips = 0;
  for (auto _ : state) {
    auto t = DelaunayRaster(angles, scan.row, scan.col, scan.grid.rows, scan.grid.cols);
    flips = t->flips;
    benchmark::DoNotOptimize(t);
  }
  state.counters["points"] = static_cast<double>(scan.size());
  state.counters["flips"] = static_cast<double>(flips);
}
// CGAL range insertion of the same (snapped) angles.
void BM_MeshCgalRangeInsert(benchmark::State& state) {
  const Scan& scan = ScanFor(state.range(0));
  const auto angles = ScanAngles(scan);
  for (auto _ : state) {
    auto t = DelaunayCgal(angles);
    benchmark::DoNotOptimize(t);
  }
  state.counters["points"] = static_cast<double>(scan.size());
}
// CGAL on the raw atan2 angles (not snapped: fewer exact cocircular cells; CGAL's best case).
void BM_MeshCgalRangeInsertRawAngles(benchmark::State& state) {
  const Scan& scan = ScanFor(state.range(0));
  std::vector<Eigen::Vector2d> angles;
  for (const auto& p : scan.points_scanner) {
    const Spherical s = ToSpherical(p);
    angles.emplace_back(s.azimuth_rad, s.elevation_rad);
  }
  for (auto _ : state) {
    auto t = DelaunayCgal(angles);
    benchmark::DoNotOptimize(t);
  }
  state.counters["points"] = static_cast<double>(scan.size());
}
void BM_MeshLiftedHull(benchmark::State& state) {
  const Scan& scan = ScanFor(state.range(0));
  const auto angles = ScanAngles(scan);
  for (auto _ : state) {
    auto t = DelaunayLiftedHull(angles);
    benchmark::DoNotOptimize(t);
  }
  state.counters["points"] = static_cast<double>(scan.size());
}
BENCHMARK(BM_MeshRasterFlip)->Arg(50000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshCgalRangeInsert)->Arg(50000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshCgalRangeInsertRawAngles)->Arg(50000)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLiftedHull)->Arg(50000)->Unit(benchmark::kMillisecond);

// The shadow filter fused with the export, per 100k input triangles (time / 100k triangles is
// reported as the counter "ms_per_100k").
void BM_ShadowFilterExport(benchmark::State& state) {
  const Scan& scan = ScanFor(state.range(0));
  const auto tri = TriangulateScan(scan).value();
  std::vector<double> range(scan.size());
  double rmax = 0.0;
  for (size_t i = 0; i < scan.size(); ++i) {
    range[i] = scan.points_scanner[i].norm();
    rmax = std::max(rmax, range[i]);
  }
  const ShadowThresholds t = ResolveShadowThresholds({}, scan.grid, rmax).value();
  std::vector<Face> kept;
  kept.reserve(tri.faces.size());
  for (auto _ : state) {
    kept.clear();
    auto c = FilterShadows(scan.points_scanner, range, tri.faces, t, kept);
    benchmark::DoNotOptimize(c);
  }
  state.counters["triangles"] = static_cast<double>(tri.faces.size());
  state.counters["per_100k"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(tri.faces.size()) / 1e5,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ShadowFilterExport)->Arg(50000)->Arg(1000000)->Unit(benchmark::kMillisecond);

// Decimation to the 24 % budget (bound 2 cm) on the 50k-point scan's filtered mesh: the paper's
// vertex decimation (Schroeder) and the quadric edge collapse.
template <DecimationMethod kMethod>
void BM_Decimate(benchmark::State& state) {
  const TriangleMesh& full = FullMesh50k();
  DecimationConfig cfg;
  cfg.max_error_m = 0.02;
  cfg.target_faces = state.range(0) == 0 ? Budget50k() : 0;
  TriangleMesh out;
  DecimationResult res;
  for (auto _ : state) {
    state.PauseTiming();
    out = full;
    state.ResumeTiming();
    auto r = Decimate(out, cfg, kMethod);
    benchmark::DoNotOptimize(r);
    res = r.value();
  }
  const Quality q = MeasureQuality(out);
  state.counters["faces_in"] = static_cast<double>(full.faces.size());
  state.counters["faces_out"] = static_cast<double>(out.faces.size());
  state.counters["passes"] = static_cast<double>(res.passes);
  state.counters["refused_topology"] = static_cast<double>(res.rejected_topology);
  state.counters["refused_flip"] = static_cast<double>(res.rejected_flip);
  state.counters["refused_error"] = static_cast<double>(res.rejected_error);
  state.counters["rms_mm"] = q.rms_to_full_mm;
  state.counters["max_mm"] = q.max_to_full_mm;
  state.counters["full_to_dec_max_mm"] = q.max_full_to_dec_mm;
  state.counters["truth20_max_mm"] = q.max_truth20_mm;
  state.counters["truth20_rms_mm"] = q.rms_truth20_mm;
}
void BM_DecimateOurs(benchmark::State& state) { BM_Decimate<DecimationMethod::kSchroeder>(state); }
void BM_DecimateQuadric(benchmark::State& state) { BM_Decimate<DecimationMethod::kQuadric>(state); }
// Arg 0: the 24 % budget; arg 1: as far as the 2 cm bound allows.
BENCHMARK(BM_DecimateOurs)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecimateQuadric)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The whole pipeline (raster Delaunay, shadow filter, decimation with a 2 cm bound); arg 1: the
// decimator (0 the paper's vertex decimation, 1 the quadric edge collapse).
void BM_Pipeline(benchmark::State& state) {
  const Scan& scan = ScanFor(state.range(0));
  TerrainMeshConfig cfg;
  cfg.decimation.max_error_m = 0.02;
  cfg.decimator = state.range(1) == 0 ? DecimationMethod::kSchroeder : DecimationMethod::kQuadric;
  TerrainMeshResult last;
  for (auto _ : state) {
    auto r = BuildTerrainMesh(scan, cfg);
    last = std::move(r.value());
  }
  state.counters["points"] = static_cast<double>(scan.size());
  state.counters["delaunay"] = static_cast<double>(last.delaunay_triangles);
  state.counters["filtered"] = static_cast<double>(last.filtered_triangles);
  state.counters["decimated"] = static_cast<double>(last.decimated_triangles);
  state.counters["delaunay_ms"] = 1e3 * last.times.delaunay_s;
  state.counters["filter_ms"] = 1e3 * last.times.shadow_filter_s;
  state.counters["decimate_ms"] = 1e3 * last.times.decimation_s;
}
BENCHMARK(BM_Pipeline)
    ->ArgsProduct({{50000, 1000000}, {0, 1}})
    ->ArgNames({"points", "quadric"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace terramesh::terrain::bench

BENCHMARK_MAIN();
