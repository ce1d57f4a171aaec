// Edge costs of one CostProfile over one TerrainGraph, computed lazily and cached: the first
// request for an edge (or a face's safety verdict) computes it, later ones read the cache (seed
// §4: "the actual cost computed only on request"). Not thread-safe: one CostModel per thread.
// docs/planning.md §Costs, §Hard limits.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string_view>
#include <vector>

#include "common/planning/cost_function.hpp"
#include "common/planning/terrain_graph.hpp"

namespace terramesh::planning {

// Why a face is or is not passable (the first limit it breaks, in this order).
enum class FaceVerdict : uint8_t {
  kUnknown = 0,  // not computed yet
  kSafe,
  kDegenerate,  // zero area
  kSlope,       // the face itself is steeper than max_slope
  kTilt,        // the plane fitted to the footprint is steeper than max_slope
  kStep,        // peak-to-trough deviation under the footprint above max_step
  kRoughness,   // RMS deviation under the footprint above max_roughness
};
std::string_view ToString(FaceVerdict v);

// The ground under the footprint of a face, from the points of the mesh in the disc no higher
// than centre + clearance: on a fine mesh the face centre and the vertices in the disc (a dense
// 0.1 m cell of a scan counts whole through its moments, its step bounded conservatively); where
// faces are larger than the footprint (fewer than 6 vertices in it), the vertices in the disc of
// every face overlapping it plus each such face's point nearest the centre. z = a x + b y + c is
// fitted by least squares; docs/planning.md §Hard limits.
struct FootprintStats {
  float tilt_rad = 0.0f;     // slope of the fitted plane
  float step_m = 0.0f;       // max - min residual
  float roughness_m = 0.0f;  // RMS residual
  int32_t faces = 0;         // faces under the footprint (face mode; 0 in vertex mode)
  int32_t points = 0;        // points fitted
};

// Frees the uninitialised storage of CostModel's footprints.
struct FootprintStorageFree {
  size_t n = 0;
  void operator()(FootprintStats* p) const { std::allocator<FootprintStats>().deallocate(p, n); }
};

class CostModel {
 public:
  static constexpr float kImpassable = std::numeric_limits<float>::infinity();

  CostModel(const TerrainGraph& graph, CostProfile profile);

  const TerrainGraph& graph() const { return *graph_; }
  const CostProfile& profile() const { return profile_; }

  // Cost of moving along undirected edge e (either way): >= 0, or kImpassable. The value is the
  // double cost rounded up to float, so a heuristic that bounds the double cost stays admissible.
  float EdgeCost(int32_t e) {
    if (edge_cost_.empty()) AllocateEdgeCaches();
    const float c = edge_cost_[static_cast<size_t>(e)];
    return std::isnan(c) ? MissingEdgeCost(e) : c;
  }
  // The same, addressed by CSR slot (the searches' sequential access path).
  float SlotCost(uint32_t slot) {
    if (slot_cost_.empty()) AllocateEdgeCaches();
    const float c = slot_cost_[slot];
    if (!std::isnan(c)) return c;
    return slot_cost_[slot] = EdgeCost(graph_->slot_edge()[slot]);
  }
  // The searches' layout: for each face its (up to) three neighbours and the costs of the moves
  // to them, side by side in one 32-byte aligned record, so a face's expansion reads one cache
  // line.
  // Usable when every face has at most three neighbours (flat() true; a non-manifold edge can
  // give more, and the searches then read the CSR slots instead).
  struct alignas(32) FlatFace {
    int32_t neighbor[3];  // -1: none
    float cost[3];        // NaN: not computed yet
  };
  bool flat() const { return !flat_.empty(); }
  const FlatFace* flat_faces() const { return flat_.data(); }
  // Cost of the move from face f to its neighbour k of the flat layout (computing it if needed).
  float FlatCost(int32_t f, int k) {
    const float c = flat_[static_cast<size_t>(f)].cost[k];
    return std::isnan(c) ? ComputeFlatCost(f, k) : c;
  }
  FaceVerdict Verdict(int32_t f) {
    const FaceVerdict v = verdict_[static_cast<size_t>(f)];
    return v == FaceVerdict::kUnknown ? ComputeVerdict(f) : v;
  }
  bool Passable(int32_t f) { return Verdict(f) == FaceVerdict::kSafe; }
  // Starts loading what computing face f's verdict reads, if it is not known yet (a hint: the
  // searches call it for the neighbours of a face before costing the moves to them).
  void PrefetchVerdict(int32_t f) const {
    if (vertex_grid_ == nullptr || verdict_[static_cast<size_t>(f)] != FaceVerdict::kUnknown) {
      return;
    }
    const Eigen::Vector3d& c = graph_->Centroid(f);
    vertex_grid_->PrefetchDisc(c.x(), c.y(), profile_.limits.footprint_radius_m);
    __builtin_prefetch(&footprint_[static_cast<size_t>(f)], 1);
  }
  // The verdict if computed already, kUnknown otherwise (computes nothing).
  FaceVerdict KnownVerdict(int32_t f) const { return verdict_[static_cast<size_t>(f)]; }
  // Footprint statistics of face f (computed with its verdict).
  const FootprintStats& Footprint(int32_t f) {
    Verdict(f);
    return footprint_[static_cast<size_t>(f)];
  }
  // Slope of the move between the centres of the faces of edge e, rad.
  double MoveSlopeRad(int32_t e) const;

  // Admissible and consistent lower bound of the cost from face f to a goal at goal_centroid:
  // w_distance * |c_f - c_goal| + w_slope * |z_f - z_goal| (a move of length d and slope theta has
  // d * theta >= d * sin(theta) = |dz|). Zero when neither weight is set.
  double Heuristic(int32_t f, const Eigen::Vector3d& goal_centroid) const {
    const Eigen::Vector3d& c = graph_->Centroid(f);
    return h_distance_ * (c - goal_centroid).norm() +
           h_climb_ * std::abs(c.z() - goal_centroid.z());
  }
  // A lower bound of every move's cost: the distance term's weight times the shortest distance
  // between adjacent centres (the other terms are >= 0), lowered by a relative 1e-6 against
  // rounding; 0 without a distance weight.
  double MinMoveCost() const {
    return profile_.weights.distance * graph_->min_centre_distance_m() * (1.0 - 1e-6);
  }
  bool has_heuristic() const { return h_distance_ > 0.0 || h_climb_ > 0.0; }
  double h_distance() const { return h_distance_; }
  double h_climb() const { return h_climb_; }

  // Computes every face verdict and edge cost now (an eager build).
  void PrecomputeAll();
  // Every edge cost (computing the missing ones), for the Boost baselines and tests.
  const std::vector<float>& AllEdgeCosts();

  // ALT landmarks (Goldberg & Harrelson 2005): exact costs from a few landmark faces to every
  // face, stored per face, so that |d(L, goal) - d(L, f)| <= d(f, goal) for every landmark L (the
  // triangle inequality on an undirected graph) bounds the cost from below; the bound is
  // consistent. Set by PrepareLandmarks (search.hpp). table[f * count + l] = d(L_l, f), +inf when
  // unreachable.
  void SetLandmarks(std::vector<int32_t> faces, std::vector<double> table);
  bool has_landmarks() const { return !landmark_faces_.empty(); }
  const std::vector<int32_t>& landmark_faces() const { return landmark_faces_; }
  const double* LandmarkRow(int32_t f) const {
    return landmark_table_.data() + static_cast<size_t>(f) * landmark_faces_.size();
  }
  // The landmark bound from face f to the goal whose row is goal_row (0 where a landmark does not
  // reach both).
  double LandmarkBound(int32_t f, const double* goal_row) const {
    const double* row = LandmarkRow(f);
    double best = 0.0;
    for (size_t l = 0; l < landmark_faces_.size(); ++l) {
      const double d = std::abs(goal_row[l] - row[l]);
      if (d > best && d != std::numeric_limits<double>::infinity()) best = d;
    }
    return best;
  }

  int64_t edges_computed() const { return edges_computed_; }
  int64_t faces_computed() const { return faces_computed_; }
  size_t MemoryBytes() const;

 private:
  // Computes edge e and stores it in every layout.
  float ComputeEdgeCost(int32_t e);
  // edge_cost_ and slot_cost_, all NaN. With the flat layout the searches do not use them, so
  // they are made on the first request by edge or slot (a first plan does not pay for them).
  void AllocateEdgeCaches();
  // Edge e not in edge_cost_: copied from the flat records when the searches computed it there
  // (they store only there), computed otherwise.
  float MissingEdgeCost(int32_t e);
  float ComputeFlatCost(int32_t f, int k);
  // The cost of the move between faces face_a < face_b across edge e (e is read only for the
  // triangle_slope term); kImpassable when a limit forbids it.
  float MoveCost(int32_t e, int32_t face_a, int32_t face_b);
  FaceVerdict ComputeVerdict(int32_t f);
  FootprintStats ComputeFootprint(int32_t f) const;

  const TerrainGraph* graph_;
  CostProfile profile_;
  double h_distance_ = 0.0, h_climb_ = 0.0;
  std::vector<float> edge_cost_;  // NaN = not computed
  std::vector<float> slot_cost_;  // the same per CSR slot (both directions)
  std::vector<FlatFace> flat_;
  std::vector<int32_t> landmark_faces_;
  std::vector<double> landmark_table_;
  std::vector<FaceVerdict> verdict_;
  // Written by ComputeVerdict before its verdict is stored; storage left unwritten until then, so
  // a first plan touches only the pages of the faces it costs.
  std::unique_ptr<FootprintStats[], FootprintStorageFree> footprint_;
  int64_t edges_computed_ = 0, faces_computed_ = 0;
  // ComputeFootprint's work space (a CostModel is used by one thread).
  mutable std::vector<double> scratch_x_, scratch_y_, scratch_z_;  // face mode's points
  mutable std::vector<FootprintRun> scratch_runs_;
  mutable std::vector<uint32_t> scratch_dense_;         // ranges of dense cells
  mutable const FootprintGrid* vertex_grid_ = nullptr;  // the footprints' grid, once made
  mutable std::vector<int32_t> scratch_ids_;
};

}  // namespace terramesh::planning
