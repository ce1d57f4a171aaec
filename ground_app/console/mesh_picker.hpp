// Picking on the map mesh: a ray from the console's camera intersected with every triangle
// (Moller & Trumbore 1997, "Fast, minimum storage ray-triangle intersection"), the nearest hit
// kept. A real intersection against the triangles, not a depth-buffer read.
#pragma once

#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "common/core/triangle_mesh.hpp"
#include "ground_app/console/orbit_camera.hpp"

namespace terramesh::ground {

struct RayHit {
  int64_t face = -1;
  double t_m = 0.0;  // distance along the (unit) ray
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  double u = 0.0, v = 0.0;  // barycentric: point = (1-u-v) a + u b + v c
  double slope_rad = 0.0;   // angle of the face's normal from +z
  int32_t source = -1;      // the face's source scan (TriangleMesh::face_source), -1 unknown
};

// Moller-Trumbore against one triangle; both sides count (a terrain seen from below still hits).
// nullopt for a miss, a hit behind the origin or a degenerate triangle.
std::optional<RayHit> IntersectTriangle(const Ray& ray, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// The nearest hit over all faces of the mesh (O(faces), run on a click: 2.5 ms for 200k faces,
// docs/bench/ui.md).
std::optional<RayHit> PickMesh(const TriangleMesh& mesh, const Ray& ray);

// The slope of a face: the angle between its normal and +z, in [0, pi/2].
double FaceSlopeRad(const TriangleMesh& mesh, size_t face);

}  // namespace terramesh::ground
