#include "common/registration/rigid_fit.hpp"

#include <cmath>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "common/core/check.hpp"

namespace terramesh::registration {

Pose3 FitRigidFromMoments(const Eigen::Vector3d& ca, const Eigen::Vector3d& cb,
                          const Eigen::Matrix3d& H) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if ((V * U.transpose()).determinant() < 0.0) S(2, 2) = -1.0;  // reflection -> rotation
  const Eigen::Matrix3d R = V * S * U.transpose();
  return MakePose(cb - R * ca, R);
}

Pose3 FitRigidPointToPoint(const std::vector<Eigen::Vector3d>& a,
                           const std::vector<Eigen::Vector3d>& b) {
  TM_CHECK_EQ(a.size(), b.size());
  TM_CHECK(a.size() >= 3) << "pairs=" << a.size();
  const double n = static_cast<double>(a.size());
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca /= n;
  cb /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  return FitRigidFromMoments(ca, cb, H);
}

Pose3 SolvePointToPlane(const PointToPlaneSystem& s, double remap_min_eigenvalue,
                        Eigen::Matrix<double, 6, 1>* step) {
  TM_CHECK(s.count >= 6) << "pairs=" << s.count;
  Eigen::Matrix<double, 6, 1> d =
      s.H.completeOrthogonalDecomposition().solve(-s.g);  // least-norm when rank-deficient
  if (remap_min_eigenvalue > 0.0) {
    // Ĥ = S H S / N with S = diag(I/L, I) (rotation block first): the per-point information in
    // metres; drop the step's components d̂ = S⁻¹ d along its weak eigenvectors.
    const double lever = std::sqrt(s.spread_m2 / static_cast<double>(s.count));
    Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Ones();
    if (lever > 0.0) w.head<3>().setConstant(1.0 / lever);
    const Eigen::Matrix<double, 6, 6> Hn =
        w.asDiagonal() * s.H * w.asDiagonal() / static_cast<double>(s.count);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(Hn);
    Eigen::Matrix<double, 6, 1> dn = w.cwiseInverse().cwiseProduct(d);
    for (int k = 0; k < 6; ++k) {
      if (es.eigenvalues()[k] < remap_min_eigenvalue) {
        const Eigen::Matrix<double, 6, 1> v = es.eigenvectors().col(k);
        dn -= v * v.dot(dn);
      }
    }
    d = w.cwiseProduct(dn);
  }
  if (step != nullptr) *step = d;
  const Eigen::Matrix3d R = QuaternionExp(d.head<3>()).toRotationMatrix();
  // x' = c + R (x − c) + δ  =  R x + (c − R c + δ)
  return MakePose(s.centroid - R * s.centroid + d.tail<3>(), R);
}

Pose3 PointToPlaneStep(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& q,
                       const std::vector<Eigen::Vector3d>& n_q, double remap_min_eigenvalue) {
  TM_CHECK_EQ(x.size(), q.size());
  TM_CHECK_EQ(x.size(), n_q.size());
  TM_CHECK(x.size() >= 6) << "pairs=" << x.size();
  PointToPlaneSystem s;
  for (const auto& p : x) s.centroid += p;
  s.centroid /= static_cast<double>(x.size());
  s.count = static_cast<int64_t>(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    Eigen::Matrix<double, 6, 1> J;
    J.head<3>() = (x[i] - s.centroid).cross(n_q[i]);
    J.tail<3>() = n_q[i];
    const double r = n_q[i].dot(x[i] - q[i]);
    s.H.noalias() += J * J.transpose();
    s.g.noalias() += J * r;
    s.spread_m2 += (x[i] - s.centroid).squaredNorm();
  }
  return SolvePointToPlane(s, remap_min_eigenvalue);
}

}  // namespace terramesh::registration
