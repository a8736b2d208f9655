// Spring relaxation (eq. 8): equilibria checked against analytic states, symmetry, an
// independent numeric energy gradient, energy decrease, fixed nodes, restart, errors.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "mimic/transfer/spring_relaxation.h"

namespace mimic {
namespace {

std::vector<glm::dvec2> gridPositions(int n, double spacing) {
  std::vector<glm::dvec2> p;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) p.emplace_back(spacing * c, spacing * r);
  return p;
}

// Central-difference gradient of springEnergy at node i: independent of the solver's forces.
glm::dvec2 numericGradient(const SpringMesh& mesh, std::vector<glm::dvec2> p, size_t i) {
  const double eps = 1e-6;
  glm::dvec2 g;
  for (int a = 0; a < 2; ++a) {
    const double x0 = p[i][a];
    p[i][a] = x0 + eps;
    const double ep = springEnergy(mesh, p);
    p[i][a] = x0 - eps;
    const double em = springEnergy(mesh, p);
    p[i][a] = x0;
    g[a] = (ep - em) / (2 * eps);
  }
  return g;
}

TEST(TransferSpringRelaxation, UniformStretchIsTheEquilibrium) {
  const int n = 9;
  const std::vector<glm::dvec2> rest = gridPositions(n, 5.0);
  const SpringMesh mesh = springMeshFromGrid(rest, n, n);
  EXPECT_EQ(mesh.springs.size(), size_t(2 * n * (n - 1) + 2 * (n - 1) * (n - 1)));
  // Boundary pinned at a 1.2x scaling about the centre: by symmetry of opposite springs the
  // scaled grid is the equilibrium of the interior.
  const glm::dvec2 centre(20.0, 20.0);
  std::vector<FixedNode> fixed;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      if (r == 0 || c == 0 || r == n - 1 || c == n - 1) {
        const uint32_t i = uint32_t(c + n * r);
        fixed.push_back({i, centre + 1.2 * (rest[i] - centre)});
      }
  RelaxationState state{rest, {}};
  Expected<RelaxationSummary> s = relaxSprings(mesh, fixed, state);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s->converged) << s->reason;
  EXPECT_LT(s->finalEnergy, s->initialEnergy);
  for (size_t i = 0; i < rest.size(); ++i) {
    const glm::dvec2 expected = centre + 1.2 * (rest[i] - centre);
    EXPECT_NEAR(state.positions[i].x, expected.x, 1e-4) << i;
    EXPECT_NEAR(state.positions[i].y, expected.y, 1e-4) << i;
  }
  for (const FixedNode& f : fixed) EXPECT_EQ(state.positions[f.node], f.target);
}

TEST(TransferSpringRelaxation, TwoCornersPulledApartGiveASymmetricEquilibrium) {
  const int n = 7;
  const std::vector<glm::dvec2> rest = gridPositions(n, 2.0);
  const SpringMesh mesh = springMeshFromGrid(rest, n, n);
  const uint32_t a = 0, b = uint32_t(n * n - 1);
  const std::vector<FixedNode> fixed = {{a, rest[a] - glm::dvec2(1.5, 1.5)},
                                        {b, rest[b] + glm::dvec2(1.5, 1.5)}};
  RelaxationState state{initialGuess(rest, fixed), {}};
  Expected<RelaxationSummary> s = relaxSprings(mesh, fixed, state);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s->converged) << s->reason;
  EXPECT_EQ(state.positions[a], fixed[0].target);
  EXPECT_EQ(state.positions[b], fixed[1].target);
  const glm::dvec2 centre(6.0, 6.0);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const glm::dvec2 p = state.positions[size_t(c + n * r)];
      // Point symmetry about the centre and mirror symmetry across the pulled diagonal.
      const glm::dvec2 opposite = state.positions[size_t((n - 1 - c) + n * (n - 1 - r))];
      const glm::dvec2 mirror = state.positions[size_t(r + n * c)];
      EXPECT_NEAR(p.x + opposite.x, 2 * centre.x, 1e-5);
      EXPECT_NEAR(p.y + opposite.y, 2 * centre.y, 1e-5);
      EXPECT_NEAR(p.x, mirror.y, 1e-5);
      EXPECT_NEAR(p.y, mirror.x, 1e-5);
    }
  // Equilibrium checked independently: the energy's numeric gradient vanishes at free nodes.
  for (size_t i = 1; i + 1 < rest.size(); ++i) {
    const glm::dvec2 g = numericGradient(mesh, state.positions, i);
    EXPECT_LT(glm::length(g), 1e-4) << i;
  }
  // The pull stretched the mesh: it is no longer at rest but its energy is lower than the guess.
  EXPECT_GT(s->finalEnergy, 0.0);
  EXPECT_LT(s->finalEnergy, s->initialEnergy);
}

TEST(TransferSpringRelaxation, EnergyDecreasesAlongTheRun) {
  const int n = 6;
  const std::vector<glm::dvec2> rest = gridPositions(n, 1.0);
  const SpringMesh mesh = springMeshFromGrid(rest, n, n);
  const std::vector<FixedNode> fixed = {{0, {-1.0, 0.0}}, {uint32_t(n - 1), {7.0, 0.5}}};
  RelaxationState state{rest, {}};
  RelaxationOptions o;
  double previous = 1e300;
  // With damping, the total (kinetic + spring) energy cannot grow; sample the spring energy
  // every few steps, where the kinetic part is small, and require an overall decrease.
  o.maxIterations = 50;
  for (int round = 0; round < 20; ++round) {
    Expected<RelaxationSummary> s = relaxSprings(mesh, fixed, state, o);
    ASSERT_TRUE(s.ok());
    if (round == 0) previous = s->initialEnergy;
    if (s->converged) break;
    EXPECT_LE(s->finalEnergy, previous * 1.0001) << round;
    previous = s->finalEnergy;
  }
}

TEST(TransferSpringRelaxation, ZeroDisplacementStaysAtRest) {
  const int n = 5;
  const std::vector<glm::dvec2> rest = gridPositions(n, 3.0);
  const SpringMesh mesh = springMeshFromGrid(rest, n, n);
  const std::vector<FixedNode> fixed = {{0, rest[0]}, {7, rest[7]}, {24, rest[24]}};
  RelaxationState state{initialGuess(rest, fixed), {}};
  EXPECT_EQ(state.positions, rest);
  Expected<RelaxationSummary> s = relaxSprings(mesh, fixed, state);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->converged);
  EXPECT_EQ(s->iterations, 0);
  EXPECT_EQ(state.positions, rest);
  EXPECT_DOUBLE_EQ(s->finalEnergy, 0.0);
}

TEST(TransferSpringRelaxation, TranslationIsReproducedByTheInitialGuess) {
  const int n = 6;
  const std::vector<glm::dvec2> rest = gridPositions(n, 2.0);
  const SpringMesh mesh = springMeshFromGrid(rest, n, n);
  const glm::dvec2 shift(3.0, -2.0);
  const std::vector<FixedNode> fixed = {{0, rest[0] + shift}, {35, rest[35] + shift}};
  RelaxationState state{initialGuess(rest, fixed), {}};
  for (size_t i = 0; i < rest.size(); ++i) {
    EXPECT_NEAR(state.positions[i].x, rest[i].x + shift.x, 1e-12);
    EXPECT_NEAR(state.positions[i].y, rest[i].y + shift.y, 1e-12);
  }
  Expected<RelaxationSummary> s = relaxSprings(mesh, fixed, state);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->iterations, 0);
}

TEST(TransferSpringRelaxation, RestartFromAConvergedStateConvergesImmediately) {
  const int n = 8;
  const std::vector<glm::dvec2> rest = gridPositions(n, 1.0);
  const SpringMesh mesh = springMeshFromGrid(rest, n, n);
  std::vector<FixedNode> fixed = {
      {0, {-0.5, -0.5}}, {uint32_t(n - 1), {7.8, 0.0}}, {uint32_t(n * n - 1), {7.0, 8.0}}};
  RelaxationState state{rest, {}};
  Expected<RelaxationSummary> first = relaxSprings(mesh, fixed, state);
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE(first->converged);
  EXPECT_GT(first->iterations, 0);
  Expected<RelaxationSummary> again = relaxSprings(mesh, fixed, state);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->converged);
  EXPECT_EQ(again->iterations, 0);
  // The user moves one point a little: the restart needs fewer steps than the first run.
  fixed[1].target.x += 0.2;
  Expected<RelaxationSummary> moved = relaxSprings(mesh, fixed, state);
  ASSERT_TRUE(moved.ok());
  EXPECT_TRUE(moved->converged);
  EXPECT_GT(moved->iterations, 0);
  EXPECT_LT(moved->iterations, first->iterations);
}

TEST(TransferSpringRelaxation, InitialGuessNeedsFewerStepsThanTheRestState) {
  const int n = 12;
  const std::vector<glm::dvec2> rest = gridPositions(n, 1.0);
  const SpringMesh mesh = springMeshFromGrid(rest, n, n);
  std::vector<FixedNode> fixed;
  for (uint32_t i : {0u, uint32_t(n - 1), uint32_t(n * (n - 1)), uint32_t(n * n - 1)})
    fixed.push_back({i, 1.3 * rest[i] + glm::dvec2(4.0, 1.0)});
  RelaxationState fromRest{rest, {}};
  RelaxationState fromGuess{initialGuess(rest, fixed), {}};
  Expected<RelaxationSummary> a = relaxSprings(mesh, fixed, fromRest);
  Expected<RelaxationSummary> b = relaxSprings(mesh, fixed, fromGuess);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->converged && b->converged);
  EXPECT_LT(b->iterations, a->iterations);
  for (size_t i = 0; i < rest.size(); ++i)
    EXPECT_LT(glm::length(fromRest.positions[i] - fromGuess.positions[i]), 1e-3) << i;
}

TEST(TransferSpringRelaxation, MaxIterationsIsReported) {
  const std::vector<glm::dvec2> rest = gridPositions(4, 1.0);
  const SpringMesh mesh = springMeshFromGrid(rest, 4, 4);
  RelaxationState state{rest, {}};
  RelaxationOptions o;
  o.maxIterations = 3;
  Expected<RelaxationSummary> s = relaxSprings(mesh, {{0, {-2.0, 0.0}}}, state, o);
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->converged);
  EXPECT_EQ(s->iterations, 3);
  EXPECT_EQ(s->reason, "maximum iterations reached");
}

TEST(TransferSpringRelaxation, TriangleSpringsUseEachEdgeOnce) {
  const std::vector<glm::dvec2> rest = {{0, 0}, {3, 0}, {0, 4}, {3, 4}};
  const SpringMesh mesh = springMeshFromTriangles(rest, {{{0, 1, 2}}, {{1, 3, 2}}});
  ASSERT_EQ(mesh.springs.size(), 5u);
  double total = 0.0;
  for (double l : mesh.restLengths) total += l;
  EXPECT_DOUBLE_EQ(total, 3 + 4 + 5 + 3 + 4);
}

TEST(TransferSpringRelaxation, BadInputsAreErrors) {
  const std::vector<glm::dvec2> rest = gridPositions(3, 1.0);
  const SpringMesh mesh = springMeshFromGrid(rest, 3, 3);
  RelaxationState state{rest, {}};
  RelaxationOptions o;
  o.timeStepFactor = 1.5;
  std::string why;
  EXPECT_FALSE(o.validate(&why));
  EXPECT_NE(why.find("timeStepFactor"), std::string::npos);
  EXPECT_FALSE(relaxSprings(mesh, {}, state, o).ok());
  EXPECT_FALSE(relaxSprings(mesh, {{99, {0, 0}}}, state).ok());
  EXPECT_FALSE(relaxSprings(mesh, {{0, {NAN, 0}}}, state).ok());
  SpringMesh broken = mesh;
  broken.springs[0] = {0, 0};
  EXPECT_FALSE(relaxSprings(broken, {}, state).ok());
  broken = mesh;
  broken.restLengths.pop_back();
  EXPECT_FALSE(relaxSprings(broken, {}, state).ok());
  RelaxationState small{{{0, 0}}, {}};
  Expected<RelaxationSummary> s = relaxSprings(mesh, {}, small);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("1 positions for 9 nodes"), std::string::npos);
}

}  // namespace
}  // namespace mimic
