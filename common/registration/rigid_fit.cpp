#include "common/registration/rigid_fit.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "common/core/check.hpp"

namespace terramesh::registration {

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
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if ((V * U.transpose()).determinant() < 0.0) S(2, 2) = -1.0;  // reflection -> rotation
  const Eigen::Matrix3d R = V * S * U.transpose();
  return MakePose(cb - R * ca, R);
}

Pose3 PointToPlaneStep(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& q,
                       const std::vector<Eigen::Vector3d>& n_q, double remap_min_eigenvalue) {
  TM_CHECK_EQ(x.size(), q.size());
  TM_CHECK_EQ(x.size(), n_q.size());
  TM_CHECK(x.size() >= 6) << "pairs=" << x.size();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : x) c += p;
  c /= static_cast<double>(x.size());
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  for (size_t i = 0; i < x.size(); ++i) {
    Eigen::Matrix<double, 6, 1> J;
    J.head<3>() = (x[i] - c).cross(n_q[i]);
    J.tail<3>() = n_q[i];
    const double r = n_q[i].dot(x[i] - q[i]);
    H.noalias() += J * J.transpose();
    g.noalias() += J * r;
  }
  Eigen::Matrix<double, 6, 1> d =
      H.completeOrthogonalDecomposition().solve(-g);  // least-norm when rank-deficient
  if (remap_min_eigenvalue > 0.0) {
    // Ĥ = S H S / N with S = diag(I/L, I) (rotation block first): the per-point information in
    // metres; drop the step's components d̂ = S⁻¹ d along its weak eigenvectors.
    double l2 = 0.0;
    for (const auto& p : x) l2 += (p - c).squaredNorm();
    const double lever = std::sqrt(l2 / static_cast<double>(x.size()));
    Eigen::Matrix<double, 6, 1> s = Eigen::Matrix<double, 6, 1>::Ones();
    if (lever > 0.0) s.head<3>().setConstant(1.0 / lever);
    const Eigen::Matrix<double, 6, 6> Hn =
        s.asDiagonal() * H * s.asDiagonal() / static_cast<double>(x.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(Hn);
    Eigen::Matrix<double, 6, 1> dn = s.cwiseInverse().cwiseProduct(d);
    for (int k = 0; k < 6; ++k) {
      if (es.eigenvalues()[k] < remap_min_eigenvalue) {
        const Eigen::Matrix<double, 6, 1> v = es.eigenvectors().col(k);
        dn -= v * v.dot(dn);
      }
    }
    d = s.cwiseProduct(dn);
  }
  const Eigen::Matrix3d R = QuaternionExp(d.head<3>()).toRotationMatrix();
  // x' = c + R (x − c) + δ  =  R x + (c − R c + δ)
  return MakePose(c - R * c + d.tail<3>(), R);
}

}  // namespace terramesh::registration
