// TriangleBvh: ray hits and closest points against brute force over every triangle, and
// analytic answers on a plane.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "mimic/geometry/bvh.h"

namespace mimic {
namespace {

// A wavy height field z = f(x, y) over [-50, 50]^2, n x n vertices.
TriMesh wavyMesh(int n) {
  TriMesh m;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const float x = -50.0f + 100.0f * float(c) / float(n - 1);
      const float y = -50.0f + 100.0f * float(r) / float(n - 1);
      m.positions.emplace_back(x, y, 8.0f * std::sin(0.1f * x) * std::cos(0.07f * y));
    }
  for (int r = 0; r + 1 < n; ++r)
    for (int c = 0; c + 1 < n; ++c) {
      const uint32_t a = uint32_t(c + n * r), b = a + 1, d = a + uint32_t(n), e = d + 1;
      m.triangles.push_back({a, b, e});
      m.triangles.push_back({a, e, d});
    }
  return m;
}

glm::dvec3 corner(const TriMesh& m, uint32_t t, int k) {
  return glm::dvec3(m.positions[m.triangles[t][size_t(k)]]);
}

TEST(TransferBvh, ClosestPointMatchesBruteForce) {
  const TriMesh mesh = wavyMesh(30);
  Expected<TriangleBvh> bvh = TriangleBvh::build(mesh);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message;
  EXPECT_GT(bvh->nodeCount(), 100u);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-70.0, 70.0);
  for (int q = 0; q < 200; ++q) {
    const glm::dvec3 p(u(rng), u(rng), 0.5 * u(rng));
    double brute = 1e300;
    for (uint32_t t = 0; t < mesh.triangleCount(); ++t)
      brute = std::min(
          brute, glm::length(p - closestPointOnTriangle(p, corner(mesh, t, 0), corner(mesh, t, 1),
                                                        corner(mesh, t, 2))));
    const SurfacePointQuery got = bvh->closestPoint(p);
    EXPECT_NEAR(got.distance, brute, 1e-9) << q;
    EXPECT_NEAR(glm::length(got.point - p), got.distance, 1e-9);
  }
}

TEST(TransferBvh, RayHitMatchesBruteForceBothWays) {
  const TriMesh mesh = wavyMesh(25);
  Expected<TriangleBvh> bvh = TriangleBvh::build(mesh);
  ASSERT_TRUE(bvh.ok());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-60.0, 60.0);
  int hits = 0;
  for (int q = 0; q < 200; ++q) {
    const glm::dvec3 o(u(rng), u(rng), 0.3 * u(rng));
    const glm::dvec3 d = glm::normalize(glm::dvec3(0.2 * u(rng), 0.2 * u(rng), 40.0));
    // Brute force over every triangle with the same |t|-nearest rule.
    double bestAbs = 1e300;
    for (uint32_t t = 0; t < mesh.triangleCount(); ++t) {
      const glm::dvec3 a = corner(mesh, t, 0), e1 = corner(mesh, t, 1) - a,
                       e2 = corner(mesh, t, 2) - a;
      // Solve o + t d = a + s e1 + w e2 by Cramer's rule.
      const double det = glm::dot(glm::cross(e1, e2), -d);
      if (std::abs(det) < 1e-12) continue;
      const glm::dvec3 rhs = o - a;
      const double s = glm::dot(glm::cross(rhs, e2), -d) / det;
      const double w = glm::dot(glm::cross(e1, rhs), -d) / det;
      const double tt = glm::dot(glm::cross(e1, e2), rhs) / det;
      if (s < 0 || w < 0 || s + w > 1) continue;
      bestAbs = std::min(bestAbs, std::abs(tt));
    }
    const std::optional<RayHit> hit = bvh->intersect(o, d, -1e9, 1e9);
    if (bestAbs == 1e300) {
      EXPECT_FALSE(hit.has_value()) << q;
      continue;
    }
    ASSERT_TRUE(hit.has_value()) << q;
    ++hits;
    EXPECT_NEAR(std::abs(hit->t), bestAbs, 1e-7) << q;
    EXPECT_NEAR(glm::length(hit->point - (o + hit->t * d)), 0.0, 1e-9);
    EXPECT_NEAR(bvh->closestPoint(hit->point).distance, 0.0, 1e-6);
  }
  EXPECT_GT(hits, 100);
}

TEST(TransferBvh, PlaneAnalytic) {
  TriMesh plane;
  plane.positions = {{-10, -10, 5}, {10, -10, 5}, {10, 10, 5}, {-10, 10, 5}};
  plane.triangles = {{0, 1, 2}, {0, 2, 3}};
  Expected<TriangleBvh> bvh = TriangleBvh::build(plane);
  ASSERT_TRUE(bvh.ok());
  std::optional<RayHit> hit = bvh->intersect({1, 2, 0}, {0, 0, 1}, 0.0, 100.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 5.0, 1e-12);
  EXPECT_NEAR(hit->barycentric.x + hit->barycentric.y + hit->barycentric.z, 1.0, 1e-12);
  // Pointing away: misses for t >= 0, hits at t = -5 when cast both ways.
  EXPECT_FALSE(bvh->intersect({1, 2, 0}, {0, 0, -1}, 0.0, 100.0).has_value());
  hit = bvh->intersect({1, 2, 0}, {0, 0, -1}, -100.0, 100.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, -5.0, 1e-12);
  EXPECT_FALSE(bvh->intersect({1, 2, 0}, {0, 0, 1}, 0.0, 4.0).has_value());
  EXPECT_FALSE(bvh->intersect({30, 2, 0}, {0, 0, 1}, 0.0, 100.0).has_value());
  // Outside the square: the closest point is on its edge.
  const SurfacePointQuery q = bvh->closestPoint({13, 0, 9});
  EXPECT_NEAR(q.distance, 5.0, 1e-12);
  EXPECT_NEAR(q.point.x, 10.0, 1e-12);
}

TEST(TransferBvh, BuildErrors) {
  EXPECT_FALSE(TriangleBvh::build(TriMesh{}).ok());
  TriMesh bad;
  bad.positions = {{0, 0, 0}, {1, 0, 0}};
  bad.triangles = {{0, 1, 2}};
  EXPECT_FALSE(TriangleBvh::build(bad).ok());
  bad.positions.push_back({NAN, 0, 0});
  Expected<TriangleBvh> b = TriangleBvh::build(bad);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("vertex 2"), std::string::npos);
}

}  // namespace
}  // namespace mimic
