// Decimation comparisons at the same triangle budget (24 % of the input): meshoptimizer's
// meshopt_simplify and CGAL Surface_mesh_simplification (Garland–Heckbert plane quadrics and
// Lindstrom–Turk). Built only with TERRAMESH_BUILD_COMPARISONS (installed by `make bench`).
#include <benchmark/benchmark.h>
#include <meshoptimizer.h>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include "tests/bench/terrain/bench_data.hpp"

namespace terramesh::terrain::bench {
namespace {

void Record(benchmark::State& state, const TriangleMesh& out) {
  const Quality q = MeasureQuality(out);
  state.counters["faces_in"] = static_cast<double>(FullMesh50k().faces.size());
  state.counters["faces_out"] = static_cast<double>(out.faces.size());
  state.counters["rms_mm"] = q.rms_to_full_mm;
  state.counters["max_mm"] = q.max_to_full_mm;
  state.counters["full_to_dec_max_mm"] = q.max_full_to_dec_mm;
  state.counters["truth20_max_mm"] = q.max_truth20_mm;
  state.counters["truth20_rms_mm"] = q.rms_truth20_mm;
}

void BM_DecimateMeshoptimizer(benchmark::State& state) {
  const TriangleMesh& full = FullMesh50k();
  std::vector<float> pos;
  pos.reserve(3 * full.vertices.size());
  // Positions relative to the first vertex keep float precision in the map frame.
  const Eigen::Vector3d o = full.vertices.front();
  for (const auto& v : full.vertices) {
    for (int k = 0; k < 3; ++k) pos.push_back(static_cast<float>(v[k] - o[k]));
  }
  std::vector<unsigned int> idx;
  for (const Face& f : full.faces) {
    for (int32_t v : f) idx.push_back(static_cast<unsigned int>(v));
  }
  std::vector<unsigned int> out(idx.size());
  size_t n = 0;
  for (auto _ : state) {
    float err = 0.0f;
    n = meshopt_simplify(out.data(), idx.data(), idx.size(), pos.data(), full.vertices.size(),
                         3 * sizeof(float), static_cast<size_t>(3 * Budget50k()), 1.0f, 0, &err);
    benchmark::DoNotOptimize(n);
  }
  TriangleMesh m;
  m.vertices = full.vertices;
  for (size_t i = 0; i + 2 < n; i += 3) {
    m.faces.push_back({static_cast<int32_t>(out[i]), static_cast<int32_t>(out[i + 1]),
                       static_cast<int32_t>(out[i + 2])});
  }
  RemoveUnreferencedVertices(m);
  Record(state, m);
}
BENCHMARK(BM_DecimateMeshoptimizer)->Unit(benchmark::kMillisecond);

using K = CGAL::Simple_cartesian<double>;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

SM ToSurfaceMesh(const TriangleMesh& m) {
  SM sm;
  std::vector<SM::Vertex_index> vi;
  vi.reserve(m.vertices.size());
  for (const auto& v : m.vertices) vi.push_back(sm.add_vertex(K::Point_3(v.x(), v.y(), v.z())));
  for (const Face& f : m.faces) {
    sm.add_face(vi[static_cast<size_t>(f[0])], vi[static_cast<size_t>(f[1])],
                vi[static_cast<size_t>(f[2])]);
  }
  return sm;
}
TriangleMesh FromSurfaceMesh(const SM& sm) {
  TriangleMesh m;
  std::vector<int32_t> idx(sm.num_vertices() + sm.number_of_removed_vertices(), -1);
  for (auto v : sm.vertices()) {
    idx[v.idx()] = static_cast<int32_t>(m.vertices.size());
    const auto& p = sm.point(v);
    m.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  for (auto f : sm.faces()) {
    Face t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) t[static_cast<size_t>(k)] = idx[v.idx()];
      ++k;
    }
    if (k == 3) m.faces.push_back(t);
  }
  return m;
}

// Stops once the mesh has at most `faces` faces, the triangle budget the other methods get
// (CGAL's Count_stop_predicate counts edges; on this mesh, with its shadow holes, 1.5 x the
// budget in edges stopped at 21.3k faces instead of 23.2k).
struct FaceCountStop {
  size_t faces;
  template <typename FT, typename Profile>
  bool operator()(const FT& /*cost*/, const Profile& profile, size_t /*initial_edges*/,
                  size_t /*current_edges*/) const {
    return profile.surface_mesh().number_of_faces() <= faces;
  }
};

void BM_DecimateCgalGarlandHeckbert(benchmark::State& state) {
  const SM input = ToSurfaceMesh(FullMesh50k());
  SM sm;
  for (auto _ : state) {
    state.PauseTiming();
    sm = input;
    state.ResumeTiming();
    const FaceCountStop stop{static_cast<size_t>(Budget50k())};
    SMS::GarlandHeckbert_plane_policies<SM, K> gh(sm);
    SMS::edge_collapse(sm, stop,
                       CGAL::parameters::get_cost(gh.get_cost()).get_placement(gh.get_placement()));
  }
  sm.collect_garbage();
  Record(state, FromSurfaceMesh(sm));
}
BENCHMARK(BM_DecimateCgalGarlandHeckbert)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_DecimateCgalLindstromTurk(benchmark::State& state) {
  const SM input = ToSurfaceMesh(FullMesh50k());
  SM sm;
  for (auto _ : state) {
    state.PauseTiming();
    sm = input;
    state.ResumeTiming();
    const FaceCountStop stop{static_cast<size_t>(Budget50k())};
    SMS::edge_collapse(sm, stop);  // Lindstrom–Turk cost and placement (the default)
  }
  sm.collect_garbage();
  Record(state, FromSurfaceMesh(sm));
}
BENCHMARK(BM_DecimateCgalLindstromTurk)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace terramesh::terrain::bench
