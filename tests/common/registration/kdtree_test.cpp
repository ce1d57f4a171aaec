#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "common/registration/kdtree.hpp"

namespace terramesh::registration {
namespace {

FeatureCloud RandomCloud(std::mt19937_64& rng, size_t n) {
  std::uniform_real_distribution<double> u(-5.0, 5.0), k(0.0, 0.33);
  std::normal_distribution<double> g(0.0, 1.0);
  FeatureCloud c;
  for (size_t i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), u(rng));
    c.normals.push_back(Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
    c.curvature.push_back(k(rng));
  }
  return c;
}

// The k-d tree on √α-scaled coordinates returns exactly the brute-force D²α minimiser.
TEST(FeatureTree, MatchesBruteForceOracleFor7DAnd3D) {
  std::mt19937_64 rng(11);
  const FeatureCloud cloud = RandomCloud(rng, 3000);
  const FeatureCloud queries = RandomCloud(rng, 500);
  for (const MetricWeights w : {MetricWeights{0.0, 0.0}, MetricWeights{0.04, 1.0},
                                MetricWeights{4.0, 0.0}, MetricWeights{0.0, 50.0}}) {
    auto tree = FeatureTree::Build(cloud, w);
    ASSERT_TRUE(tree.ok()) << tree.error().ToString();
    EXPECT_EQ(tree->dimension(), w.is_3d() ? 3 : 7);
    for (size_t i = 0; i < queries.size(); ++i) {
      const auto a = tree->Nearest(queries.points[i], queries.normals[i], queries.curvature[i]);
      const auto b =
          BruteForceNearest(cloud, w, queries.points[i], queries.normals[i], queries.curvature[i]);
      ASSERT_EQ(a.index, b.index) << "query " << i << " weights " << w.normal_weight_m2 << ","
                                  << w.curvature_weight_m2;
      EXPECT_NEAR(a.distance2, b.distance2, 1e-9);
      const size_t j = static_cast<size_t>(a.index);
      EXPECT_NEAR(a.distance2,
                  w.is_3d() ? (cloud.points[j] - queries.points[i]).squaredNorm()
                            : WeightedDistance2(w, cloud.points[j], cloud.normals[j],
                                                cloud.curvature[j], queries.points[i],
                                                queries.normals[i], queries.curvature[i]),
                  1e-9);
    }
  }
}

// Above 4096 points the tree is two halves; a search from a hint, bounded by a distance, returns
// exactly the brute-force minimiser when it lies within the bound (+infinity and the hint beyond),
// for a tree built on one thread or two.
TEST(FeatureTree, HintedBoundedSearchMatchesBruteForceOnBothHalves) {
  std::mt19937_64 rng(12);
  const FeatureCloud cloud = RandomCloud(rng, 9000);
  const FeatureCloud queries = RandomCloud(rng, 600);
  std::uniform_int_distribution<int32_t> any(-1, 8999);
  std::uniform_real_distribution<double> radius(0.05, 0.6);
  for (const MetricWeights w : {MetricWeights{0.0, 0.0}, MetricWeights{0.04, 1.0}}) {
    auto one = FeatureTree::Build(cloud, w, 1);
    auto two = FeatureTree::Build(cloud, w, 2);
    ASSERT_TRUE(one.ok() && two.ok());
    int inside = 0, beyond = 0;
    for (size_t i = 0; i < queries.size(); ++i) {
      const auto b =
          BruteForceNearest(cloud, w, queries.points[i], queries.normals[i], queries.curvature[i]);
      const int32_t hint = any(rng);
      const double bound2 =
          i % 5 == 0 ? std::numeric_limits<double>::infinity() : std::pow(radius(rng), 2);
      const auto a =
          one->Nearest(queries.points[i], queries.normals[i], queries.curvature[i], hint, bound2);
      const auto c =
          two->Nearest(queries.points[i], queries.normals[i], queries.curvature[i], hint, bound2);
      EXPECT_EQ(a.index, c.index);
      EXPECT_EQ(a.distance2, c.distance2);
      if (b.distance2 <= bound2) {
        ++inside;
        ASSERT_EQ(a.index, b.index) << "query " << i << " hint " << hint;
        EXPECT_NEAR(a.distance2, b.distance2, 1e-12);
      } else {
        ++beyond;
        EXPECT_EQ(a.index, hint);
        EXPECT_EQ(a.distance2, std::numeric_limits<double>::infinity());
      }
    }
    EXPECT_GT(inside, 100);  // both cases are exercised
    EXPECT_GT(beyond, 100);
  }
}

// With a large normal weight the 7-D search prefers a farther point whose normal agrees.
TEST(FeatureTree, NormalWeightChangesTheMatch) {
  FeatureCloud c;
  c.points = {{0.1, 0, 0}, {0.5, 0, 0}};
  c.normals = {{0, 0, 1}, {1, 0, 0}};
  c.curvature = {0.0, 0.0};
  const Eigen::Vector3d q(0, 0, 0), nq(1, 0, 0);
  EXPECT_EQ(FeatureTree::Build(c, {0.0, 0.0})->Nearest(q, nq, 0.0).index, 0);
  EXPECT_EQ(FeatureTree::Build(c, {1.0, 0.0})->Nearest(q, nq, 0.0).index, 1);
}

TEST(FeatureTree, RejectsBadInput) {
  FeatureCloud empty;
  EXPECT_FALSE(FeatureTree::Build(empty, {}).ok());
  FeatureCloud c;
  c.points = {{0, 0, 0}};
  EXPECT_FALSE(FeatureTree::Build(c, {1.0, 0.0}).ok());  // no normals for 7-D
  EXPECT_FALSE(FeatureTree::Build(c, {-1.0, 0.0}).ok());
  c.points = {{0, std::nan(""), 0}};
  const auto r = FeatureTree::Build(c, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("point 0"), std::string::npos);
}

TEST(PointTree, KnnAndRadiusMatchBruteForce) {
  std::mt19937_64 rng(5);
  const FeatureCloud cloud = RandomCloud(rng, 2000);
  auto tree = PointTree::Build(cloud.points);
  ASSERT_TRUE(tree.ok());
  std::vector<Neighbor> out;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d q = cloud.points[static_cast<size_t>(i) * 7] + Eigen::Vector3d(0.1, 0, 0);
    std::vector<std::pair<double, int32_t>> all;
    for (size_t j = 0; j < cloud.size(); ++j) {
      all.push_back({(cloud.points[j] - q).squaredNorm(), static_cast<int32_t>(j)});
    }
    std::sort(all.begin(), all.end());
    tree->Knn(q, 8, out);
    ASSERT_EQ(out.size(), 8u);
    for (size_t k = 0; k < 8; ++k) EXPECT_EQ(out[k].index, all[k].second);
    tree->Radius(q, 1.0, out);
    const auto within =
        std::count_if(all.begin(), all.end(), [](const auto& p) { return p.first <= 1.0; });
    EXPECT_EQ(static_cast<long>(out.size()), within);
    EXPECT_EQ(tree->Nearest(q).index, all[0].second);
  }
}

}  // namespace
}  // namespace terramesh::registration
