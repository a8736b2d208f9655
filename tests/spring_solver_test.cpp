#include "mimic/sim/spring_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "test_meshes.h"

namespace mimic {
namespace {

// A wavy c x r grid, x mirror-symmetric about 0, triangulated with mirrored diagonals.
TriMesh grid(int c, int r, float spacing = 2.0f) {
  TriMesh m;
  for (int j = 0; j < r; ++j)
    for (int i = 0; i < c; ++i) {
      const float x = (i - 0.5f * (c - 1)) * spacing, y = j * spacing;
      m.positions.push_back({x, y, 3.0f * std::cos(0.05f * x) + 0.5f * std::sin(0.3f * y)});
    }
  for (int j = 0; j + 1 < r; ++j)
    for (int i = 0; i + 1 < c; ++i) {
      const uint32_t a = j * c + i, b = a + 1, d = a + c, e = d + 1;
      if (2 * i + 1 < c - 1) {
        m.triangles.push_back({a, b, e});
        m.triangles.push_back({a, e, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, e, d});
      }
    }
  return m;
}

SpringSolver makeSolver(const TriMesh& mesh, SpringModelOptions mo = {},
                        SpringSolverOptions so = {}) {
  Expected<SpringModel> model = buildSpringModel(mesh, mo);
  EXPECT_TRUE(model.ok());
  return SpringSolver(std::move(model).value(), so);
}

// The interior edges (two triangles) whose ends both pass `keep`, each once.
template <typename Keep>
std::vector<std::array<uint32_t, 2>> interiorEdges(const TriMesh& mesh, Keep keep) {
  std::vector<std::array<uint32_t, 2>> all, out;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      all.push_back({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i + 1 < all.size(); ++i)
    if (all[i] == all[i + 1] && keep(all[i][0]) && keep(all[i][1])) out.push_back(all[i]);
  return out;
}

std::vector<std::array<uint32_t, 2>> interiorEdges(const TriMesh& mesh) {
  return interiorEdges(mesh, [](uint32_t) { return true; });
}

TEST(SpringModel, OneSpringPerEdgePlusOneBendingSpringPerInteriorEdge) {
  const int c = 7, r = 5;
  const SpringModel m = *buildSpringModel(grid(c, r));
  const size_t edges = size_t((c - 1) * r + c * (r - 1) + (c - 1) * (r - 1));
  const size_t boundary = size_t(2 * (c - 1) + 2 * (r - 1));
  EXPECT_EQ(m.springCount(), edges + (edges - boundary));
  for (size_t s = 0; s < m.springCount(); ++s) {
    EXPECT_LT(m.springA[s], m.springB[s]);
    EXPECT_GT(m.restLength[s], 0.0f);
  }
  // The internal order is a permutation.
  std::vector<uint32_t> sorted = m.order;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], i);
}

TEST(SpringModel, RejectsBadInput) {
  TriMesh broken = grid(4, 4);
  broken.triangles[0][1] = 999;
  EXPECT_FALSE(buildSpringModel(broken).ok());
  SpringModelOptions o;
  o.vertexMass = 0.0f;
  EXPECT_FALSE(buildSpringModel(grid(4, 4), o).ok());
  o = {};
  o.edgeStiffness = std::nanf("");
  EXPECT_FALSE(buildSpringModel(grid(4, 4), o).ok());
  o = {};
  o.stiffnessScale = {1.0f, 2.0f};
  EXPECT_FALSE(buildSpringModel(grid(4, 4), o).ok());
  o = {};
  o.restScale = {1.0f, 2.0f};
  EXPECT_FALSE(buildSpringModel(grid(4, 4), o).ok());
  o.restScale.assign(16, 1.0f);
  EXPECT_TRUE(buildSpringModel(grid(4, 4), o).ok());
  o.restScale[3] = -0.5f;
  EXPECT_FALSE(buildSpringModel(grid(4, 4), o).ok());
  o.restScale[3] = std::nanf("");
  EXPECT_FALSE(buildSpringModel(grid(4, 4), o).ok());
  SpringModel short_ = *buildSpringModel(grid(4, 4));
  short_.restScale.resize(3);
  EXPECT_FALSE(SpringSolver::create(short_, {}).ok());
  SpringSolverOptions so;
  so.safety = 1.5f;
  EXPECT_FALSE(SpringSolver::create(*buildSpringModel(grid(4, 4)), so).ok());
}

TEST(SpringSolver, ZeroForceLeavesTheFaceExactlyAtRest) {
  const TriMesh mesh = grid(20, 15);
  SpringModelOptions hinged;
  hinged.hingeEdges = interiorEdges(mesh);
  for (const SpringModelOptions& mo : {SpringModelOptions{}, hinged}) {
    SpringSolver solver = makeSolver(mesh, mo);
    for (int f = 0; f < 30; ++f) solver.advance(1.0f / 30.0f);
    const auto p = solver.positions();
    for (size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p[i], mesh.positions[i]) << i;
    EXPECT_EQ(solver.kineticEnergy(), 0.0);
    EXPECT_EQ(solver.springEnergy(), 0.0);
  }
}

// eq. 9 stepped the plain way, in double, straight from the model: forces summed over all
// springs first, then symplectic Euler with the exact damping decay. The rest feedback's scale
// per mesh vertex (empty: 1) is taken from the options, not from the model.
std::vector<glm::dvec3> referenceSteps(const SpringModel& m, const SpringSolverOptions& so,
                                       const std::vector<float>& restScale,
                                       std::vector<glm::dvec3> x,
                                       const std::vector<glm::dvec3>& ext, double dt, int steps) {
  const size_t n = m.vertexCount();
  std::vector<glm::dvec3> v(n, glm::dvec3(0.0)), f(n);
  for (int t = 0; t < steps; ++t) {
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec3 d = glm::dvec3(m.restX[i], m.restY[i], m.restZ[i]) - x[i];
      const glm::dvec3 nn(m.normal[3 * i], m.normal[3 * i + 1], m.normal[3 * i + 2]);
      const double scale = restScale.empty() ? 1.0 : double(restScale[m.order[i]]);
      f[i] = ext[i] + scale * (double(so.restStiffness) * d +
                               double(so.restNormalStiffness) * glm::dot(nn, d) * nn);
    }
    for (size_t s = 0; s < m.springCount(); ++s) {
      const glm::dvec3 d = x[m.springB[s]] - x[m.springA[s]];
      const double len = glm::length(d);
      const glm::dvec3 fs = double(m.stiffness[s]) * (len - double(m.restLength[s])) / len * d;
      f[m.springA[s]] += fs;
      f[m.springB[s]] -= fs;
    }
    for (size_t i = 0; i < n; ++i) {
      v[i] = (v[i] + dt / double(m.mass[i]) * f[i]) *
             std::exp(-double(so.damping) * dt / double(m.mass[i]));
      x[i] += dt * v[i];
    }
  }
  return x;
}

TEST(SpringSolver, StepMatchesThePlainEquations) {
  // The solver's single sweep (forces summed in registers, vertices integrated as soon as their
  // springs are done) against eq. 9 summed the plain way in double: the same physics, only the
  // float rounding differs. A grid far from rest with stiffness varying per vertex and a force
  // on every vertex, so every term and every spring matters; the rest feedback scaled per
  // vertex too.
  const TriMesh mesh = grid(23, 17);
  SpringModelOptions mo;
  mo.stiffnessScale.resize(mesh.vertexCount());
  mo.restScale.resize(mesh.vertexCount());
  for (size_t i = 0; i < mo.stiffnessScale.size(); ++i) {
    mo.stiffnessScale[i] = 0.5f + float(i % 7) * 0.3f;
    mo.restScale[i] = 0.4f + float(i % 5) * 0.45f;
  }
  SpringSolver solver = makeSolver(mesh, mo);
  const SpringModel& m = solver.model();
  const size_t n = m.vertexCount();
  std::vector<glm::vec3> p = solver.positions(), f(n);
  for (size_t i = 0; i < n; ++i) {
    p[i] += glm::vec3(0.3f * std::sin(1.7f * float(i)), 0.2f * std::cos(0.9f * float(i)),
                      0.4f * std::sin(0.3f * float(i)));
    f[i] = {std::sin(0.5f * float(i)), 2.0f, -1.0f};
  }
  ASSERT_TRUE(solver.setPositions(p).ok());
  ASSERT_TRUE(solver.setExternalForces(f).ok());
  std::vector<glm::dvec3> x(n), ext(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = glm::dvec3(p[m.order[i]]);
    ext[i] = glm::dvec3(f[m.order[i]]);
  }
  const float dt = solver.stableTimeStep();
  for (int k = 0; k < 40; ++k) solver.step(dt);
  const std::vector<glm::dvec3> expected = referenceSteps(m, {}, mo.restScale, x, ext, dt, 40);
  const std::vector<glm::vec3> got = solver.positions();
  double worst = 0.0, moved = 0.0;
  for (size_t i = 0; i < n; ++i) {
    worst = std::max(worst, glm::length(glm::dvec3(got[m.order[i]]) - expected[i]));
    moved = std::max(moved, glm::length(expected[i] - x[i]));
  }
  EXPECT_GT(moved, 0.05);  // the test moves the mesh
  EXPECT_LT(worst, 2e-5);  // float rounding over 40 steps, not a different equation
}

TEST(SpringSolver, SpringOrderAndDirectionInTheModelDoNotMatter) {
  // The step sorts the springs by their smaller end itself: a model listing them backwards,
  // each from its larger end, moves the same way (the sums run in another order, so the
  // floats may differ in the last bits).
  const TriMesh mesh = grid(14, 11);
  SpringModel model = *buildSpringModel(mesh);
  SpringModel flipped = model;
  std::reverse(flipped.springA.begin(), flipped.springA.end());
  std::reverse(flipped.springB.begin(), flipped.springB.end());
  std::reverse(flipped.stiffness.begin(), flipped.stiffness.end());
  std::reverse(flipped.restLength.begin(), flipped.restLength.end());
  std::swap(flipped.springA, flipped.springB);
  SpringSolver a(std::move(model), {}), b(std::move(flipped), {});
  std::vector<glm::vec3> f(mesh.vertexCount(), glm::vec3(0.0f));
  f[30] = {0.0f, 0.0f, 40.0f};
  f[77] = {25.0f, -10.0f, 0.0f};
  ASSERT_TRUE(a.setExternalForces(f).ok());
  ASSERT_TRUE(b.setExternalForces(f).ok());
  for (int k = 0; k < 10; ++k) {
    a.advance(1.0f / 30.0f);
    b.advance(1.0f / 30.0f);
  }
  const auto pa = a.positions(), pb = b.positions();
  double moved = 0.0;
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_LT(glm::length(pa[i] - pb[i]), 1e-4f) << "vertex " << i;
    moved = std::max(moved, double(glm::length(pa[i] - mesh.positions[i])));
  }
  EXPECT_GT(moved, 0.05);
}

TEST(SpringSolver, RestoringAStateResumesBitForBit) {
  // A checkpoint is the whole dynamic state: resuming from it must give the same bytes as
  // never having stopped (the frame evaluator's partial ranges rely on it).
  const TriMesh mesh = grid(16, 12);
  SpringSolver a = makeSolver(mesh);
  std::vector<glm::vec3> f(mesh.vertexCount(), glm::vec3(0.0f));
  for (size_t i = 0; i < f.size(); ++i) f[i] = {0.0f, std::sin(0.3f * float(i)), 0.4f};
  ASSERT_TRUE(a.setExternalForces(f).ok());
  for (int k = 0; k < 5; ++k) a.advance(1.0f / 30.0f);
  const SpringState mid = a.state();
  for (int k = 0; k < 5; ++k) a.advance(1.0f / 30.0f);

  SpringSolver b = makeSolver(mesh);
  ASSERT_TRUE(b.setExternalForces(f).ok());
  ASSERT_TRUE(b.setState(mid).ok());
  EXPECT_GT(b.kineticEnergy(), 0.0);  // the velocities came back too
  for (int k = 0; k < 5; ++k) b.advance(1.0f / 30.0f);
  EXPECT_EQ(a.state(), b.state());

  SpringSolver other = makeSolver(grid(5, 5));
  EXPECT_FALSE(other.setState(mid).ok());
  SpringState bad = mid;
  bad.velocity[7] = std::numeric_limits<float>::quiet_NaN();
  const SpringState before = b.state();
  EXPECT_FALSE(b.setState(bad).ok());
  EXPECT_EQ(b.state(), before);
}

// Shuffled vertex numbers, so the solver's breadth-first order differs from the file's.
TriMesh shuffledMesh(const TriMesh& mesh, unsigned seed) {
  std::vector<uint32_t> perm(mesh.vertexCount());
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(seed));
  TriMesh out = mesh;
  for (size_t i = 0; i < perm.size(); ++i) out.positions[perm[i]] = mesh.positions[i];
  for (auto& t : out.triangles)
    for (auto& v : t) v = perm[v];
  return out;
}

TEST(SpringSolver, FusedStepsGiveTheBitsOfSeparateSteps) {
  // step(dt, n) runs up to four steps in one pass, each a few chunks behind the one before;
  // it must be exactly n calls of step(dt). Two components (one shuffled, with varying
  // stiffness), so the sweep has vertices far apart and a ragged spring count.
  TriMesh mesh = grid(61, 47);
  const TriMesh second = shuffledMesh(grid(23, 17, 1.5f), 3);
  const uint32_t offset = uint32_t(mesh.vertexCount());
  for (glm::vec3 p : second.positions) mesh.positions.push_back(p + glm::vec3(200.0f, 0.0f, 0.0f));
  for (auto t : second.triangles)
    mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  SpringModelOptions mo;
  mo.stiffnessScale.resize(mesh.vertexCount());
  for (float& k : mo.stiffnessScale) k = 1.5f + u(rng);
  mo.restScale.resize(mesh.vertexCount());
  for (float& k : mo.restScale) k = 1.2f + u(rng);
  std::vector<glm::vec3> f(mesh.vertexCount()), p = mesh.positions;
  for (size_t i = 0; i < f.size(); ++i) {
    f[i] = 30.0f * glm::vec3(u(rng), u(rng), u(rng));
    p[i] += 0.3f * glm::vec3(u(rng), u(rng), u(rng));
  }
  // And with hinges on a band across the first component (their pass waits for the step
  // before to have integrated all their vertices).
  SpringModelOptions hinged = mo;
  hinged.hingeEdges = interiorEdges(mesh, [](uint32_t v) { return v >= 20 * 61 && v < 26 * 61; });
  for (const SpringModelOptions& options : {mo, hinged}) {
    SpringSolver fused = makeSolver(mesh, options), separate = makeSolver(mesh, options);
    for (SpringSolver* s : {&fused, &separate}) {
      ASSERT_TRUE(s->setExternalForces(f).ok());
      ASSERT_TRUE(s->setPositions(p).ok());
    }
    const float dt = fused.stableTimeStep();
    for (int count : {1, 2, 3, 4, 5, 7, 9}) {
      fused.step(dt, count);
      for (int k = 0; k < count; ++k) separate.step(dt);
      ASSERT_EQ(fused.state(), separate.state()) << count << " steps";
    }
    EXPECT_GT(fused.kineticEnergy(), 0.0);  // it really moved
    // advance() uses the fused steps: the same bits as its substeps one by one.
    const StepSummary frame = fused.advance(1.0f / 24.0f);
    ASSERT_GT(frame.substeps, 4);
    for (int k = 0; k < frame.substeps; ++k) separate.step(frame.substep);
    EXPECT_EQ(fused.state(), separate.state());
  }
}

TEST(SpringSolver, ThreadsGiveTheBitsOfOneThread) {
  // With threads, consecutive substeps run on different threads, each following the one before
  // chunk by chunk: any missed dependency would show as different bits (run many frames so a
  // race has chances to show).
  const TriMesh mesh = shuffledMesh(grid(53, 41), 6);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<glm::vec3> f(mesh.vertexCount()), p = mesh.positions;
  for (size_t i = 0; i < f.size(); ++i) {
    f[i] = 40.0f * glm::vec3(u(rng), u(rng), u(rng));
    p[i] += 0.4f * glm::vec3(u(rng), u(rng), u(rng));
  }
  // With hinges on a band of the grid, whose pass each thread runs for its own step.
  SpringModelOptions mo;
  mo.hingeEdges = interiorEdges(mesh, [&](uint32_t v) {
    const float y = mesh.positions[v].y;
    return y > 30.0f && y < 42.0f;
  });
  const auto solver = [&](int threads) {
    SpringSolverOptions so;
    so.threads = threads;
    SpringSolver s = makeSolver(mesh, mo, so);
    EXPECT_TRUE(s.setExternalForces(f).ok());
    EXPECT_TRUE(s.setPositions(p).ok());
    return s;
  };
  SpringSolver one = solver(1), two = solver(2), three = solver(3);
  const float dt = one.stableTimeStep();
  for (int count : {1, 2, 3, 5, 8}) {
    one.step(dt, count);
    two.step(dt, count);
    three.step(dt, count);
    ASSERT_EQ(two.state(), one.state()) << count << " steps";
    ASSERT_EQ(three.state(), one.state()) << count << " steps";
  }
  for (int frame = 0; frame < 30; ++frame) {
    one.advance(1.0f / 24.0f);
    two.advance(1.0f / 24.0f);
    three.advance(1.0f / 24.0f);
  }
  EXPECT_EQ(two.state(), one.state());
  EXPECT_EQ(three.state(), one.state());
  EXPECT_GT(one.kineticEnergy(), 0.0);
  SpringSolverOptions bad;
  bad.threads = 0;
  EXPECT_FALSE(bad.validate().ok());
  bad.threads = 9;
  EXPECT_FALSE(bad.validate().ok());
}

TEST(SpringSolver, EverySimdKernelGivesTheSameBits) {
  // The portable (SSE2) sweep is the reference; AVX2 and AVX-512, where this CPU has them, must
  // round every operation the same way (no FMA), so renders match across a farm's machines.
  // The rest feedback varies per vertex (its stiffness rides in the rest data's fourth float).
  const TriMesh mesh = shuffledMesh(grid(37, 29), 8);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  SpringModelOptions mo;
  mo.restScale.resize(mesh.vertexCount());
  for (float& k : mo.restScale) k = 1.0f + 0.8f * u(rng);
  std::vector<glm::vec3> f(mesh.vertexCount()), p = mesh.positions;
  for (size_t i = 0; i < f.size(); ++i) {
    f[i] = 50.0f * glm::vec3(u(rng), u(rng), u(rng));
    p[i] += 0.5f * glm::vec3(u(rng), u(rng), u(rng));
  }
  const auto run = [&](SimdKernel kernel) {
    SpringSolverOptions so;
    so.kernel = kernel;
    EXPECT_TRUE(so.validate().ok()) << simdKernelName(kernel);
    SpringSolver s = makeSolver(mesh, mo, so);
    EXPECT_EQ(s.kernel(), kernel);
    EXPECT_TRUE(s.setExternalForces(f).ok());
    EXPECT_TRUE(s.setPositions(p).ok());
    s.step(s.stableTimeStep());
    for (int k = 0; k < 6; ++k) s.advance(1.0f / 30.0f);
    return s.state();
  };
  const SpringState reference = run(SimdKernel::kPortable);
  int compared = 0;
  for (SimdKernel k : {SimdKernel::kAvx2, SimdKernel::kAvx512}) {
    if (!simdKernelSupported(k)) continue;
    EXPECT_EQ(run(k), reference) << simdKernelName(k);
    ++compared;
  }
  SpringSolverOptions automatic;
  EXPECT_NE(makeSolver(mesh, {}, automatic).kernel(), SimdKernel::kAuto);
  RecordProperty("kernels_compared", compared);
}

TEST(SpringSolver, UniformForceTranslatesByForceOverRestStiffness) {
  // A uniform force leaves every spring at rest length; only F_r = k (P0 - P) resists.
  const TriMesh mesh = grid(12, 10);
  SpringSolverOptions so;
  so.damping = 1.0f;
  so.restNormalStiffness = 0.0f;
  SpringSolver solver = makeSolver(mesh, {}, so);
  const glm::vec3 f(0.5f, -1.0f, 2.0f);
  ASSERT_TRUE(solver.setExternalForces(std::vector<glm::vec3>(mesh.vertexCount(), f)).ok());
  for (int k = 0; k < 300; ++k) solver.advance(1.0f / 30.0f);
  const auto p = solver.positions();
  for (size_t i = 0; i < p.size(); ++i)
    EXPECT_LT(glm::length(p[i] - mesh.positions[i] - f / so.restStiffness), 1e-3f);
}

TEST(SpringSolver, RestScaleScalesTheFeedbackPerVertex) {
  // The same uniform force on a sheet whose rest feedback is scaled by s: every spring stays at
  // rest length, so the sheet moves by f / (s k_r) along the surface and f / (s (k_r + k_n))
  // along the normal; the energy and the stable step count s k_r and s k_n.
  TriMesh mesh = grid(12, 10);
  mesh.normals.assign(mesh.vertexCount(), glm::vec3(0.0f, 0.0f, 1.0f));
  SpringSolverOptions so;
  so.damping = 1.0f;
  const float s = 2.5f;
  SpringModelOptions mo;
  mo.restScale.assign(mesh.vertexCount(), s);
  SpringSolver solver = makeSolver(mesh, mo, so);
  const glm::vec3 f(0.5f, -1.0f, 2.0f);
  ASSERT_TRUE(solver.setExternalForces(std::vector<glm::vec3>(mesh.vertexCount(), f)).ok());
  for (int k = 0; k < 300; ++k) solver.advance(1.0f / 30.0f);
  const double kr = s * so.restStiffness, kn = s * so.restNormalStiffness;
  const glm::dvec3 expected(f.x / kr, f.y / kr, f.z / (kr + kn));
  const auto p = solver.positions();
  for (size_t i = 0; i < p.size(); ++i)
    EXPECT_LT(glm::length(glm::dvec3(p[i] - mesh.positions[i]) - expected), 1e-4) << i;
  const double perVertex =
      0.5 * kr * glm::dot(expected, expected) + 0.5 * kn * expected.z * expected.z;
  const double n = double(mesh.vertexCount());
  EXPECT_NEAR(solver.springEnergy(), perVertex * n, 1e-3 * perVertex * n);
  // Gershgorin per node, computed here from the model: max (2 sum k + s (k_r + k_n)) / m.
  const SpringModel& m = solver.model();
  std::vector<double> ksum(m.vertexCount(), 0.0);
  for (size_t k = 0; k < m.springCount(); ++k) {
    ksum[m.springA[k]] += m.stiffness[k];
    ksum[m.springB[k]] += m.stiffness[k];
  }
  double lambda = 0.0;
  for (size_t i = 0; i < ksum.size(); ++i)
    lambda = std::max(lambda, (2.0 * ksum[i] + kr + kn) / double(m.mass[i]));
  EXPECT_NEAR(solver.stableTimeStep(), so.safety * 2.0 / std::sqrt(lambda), 1e-6);
  // Reset to rest leaves the positions exactly at rest (the feedback's stiffness rides in the
  // rest data's fourth float, not in the positions).
  solver.resetToRest();
  EXPECT_EQ(solver.positions(), mesh.positions);
  EXPECT_EQ(solver.springEnergy(), 0.0);
}

TEST(SpringSolver, InternalForcesConserveMomentum) {
  const TriMesh mesh = grid(10, 10);
  SpringSolverOptions so;
  so.damping = 0.0f;
  so.restStiffness = 0.0f;
  so.restNormalStiffness = 0.0f;
  SpringSolver solver = makeSolver(mesh, {}, so);
  std::mt19937 rng(1);
  std::normal_distribution<float> n(0.0f, 0.3f);
  auto p = mesh.positions;
  for (auto& q : p) q += glm::vec3(n(rng), n(rng), n(rng));
  ASSERT_TRUE(solver.setPositions(p).ok());
  const auto centroid = [](const std::vector<glm::vec3>& v) {
    glm::dvec3 c(0.0);
    for (const auto& q : v) c += glm::dvec3(q);
    return c / double(v.size());
  };
  const glm::dvec3 before = centroid(solver.positions());
  for (int f = 0; f < 20; ++f) solver.advance(1.0f / 30.0f);
  // Zero total force: the centre of mass does not move (equal masses, zero initial velocity).
  EXPECT_LT(glm::length(centroid(solver.positions()) - before), 1e-3);
  EXPECT_GT(solver.kineticEnergy(), 0.0);
}

TEST(SpringSolver, DampedEnergyDecreases) {
  const TriMesh mesh = grid(16, 12);
  SpringSolver solver = makeSolver(mesh);
  auto p = mesh.positions;
  for (size_t i = 0; i < p.size(); i += 3) p[i].z += 1.5f;
  ASSERT_TRUE(solver.setPositions(p).ok());
  double energy = solver.springEnergy() + solver.kineticEnergy();
  const double initial = energy;
  for (int f = 0; f < 60; ++f) {
    solver.advance(1.0f / 30.0f);
    const double e = solver.springEnergy() + solver.kineticEnergy();
    // Symplectic Euler's energy wobbles at round-off level once the motion has died out.
    if (energy > 1e-4 * initial) {
      EXPECT_LE(e, energy * 1.0001) << "frame " << f;
    }
    energy = e;
  }
  EXPECT_LT(energy, 1e-2 * initial);
}

// Two flat n x n sheets of 2 mm cells facing each other `gap` mm apart, the second shifted by
// (0.5, 0.3) mm (so that its vertices lie over the first's triangles), as the contact surfaces.
struct TwoSheets {
  TriMesh mesh;
  SpringModelOptions options;
  int n = 0;
  size_t half = 0;  // the first sheet's vertices, then the second's
};

TwoSheets twoSheets(int n, float gap) {
  TwoSheets t;
  for (int sheet = 0; sheet < 2; ++sheet) {
    const uint32_t base = uint32_t(t.mesh.positions.size());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        t.mesh.positions.push_back({2.0f * i + 0.5f * sheet, 2.0f * j + 0.3f * sheet, sheet * gap});
    auto& tris = sheet == 0 ? t.options.contactFirst : t.options.contactSecond;
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const uint32_t a = base + uint32_t(j * n + i), b = a + 1, d = a + uint32_t(n), e = d + 1;
        tris.push_back({a, b, e});
        tris.push_back({a, e, d});
      }
    t.mesh.triangles.insert(t.mesh.triangles.end(), tris.begin(), tris.end());
  }
  t.n = n;
  t.half = size_t(n) * size_t(n);
  return t;
}

// Forces pressing the sheets into each other, f along z on each.
std::vector<glm::vec3> pressing(const TwoSheets& t, float f) {
  std::vector<glm::vec3> out(t.mesh.positions.size(), glm::vec3(0.0f, 0.0f, f));
  for (size_t i = t.half; i < out.size(); ++i) out[i].z = -f;
  return out;
}

// Pairs of triangles of the two sheets that intersect (an edge of one crosses the other).
int sheetCrossings(const TwoSheets& t, const std::vector<glm::vec3>& p) {
  int n = 0;
  for (const auto& x : t.options.contactFirst)
    for (const auto& y : t.options.contactSecond) n += testing_meshes::trianglesIntersect(p, x, y);
  return n;
}

TEST(SpringSolver, ContactKeepsPressedSheetsApart) {
  // Pressed with 400 each, the rest feedback alone (k_r + k_n = 420) would carry each sheet
  // 0.95 mm: through the other, 1.2 mm away. With contact they stop the thickness apart.
  const TwoSheets t = twoSheets(12, 1.2f);
  for (const bool contact : {false, true}) {
    SpringModelOptions mo = t.options;
    if (!contact) mo.contactFirst.clear();
    SpringSolver solver = makeSolver(t.mesh, mo);
    ASSERT_TRUE(solver.setExternalForces(pressing(t, 400.0f)).ok());
    for (int f = 0; f < 90; ++f) {
      solver.advance(1.0f / 30.0f);
      if (contact && f % 10 == 0) {
        EXPECT_EQ(sheetCrossings(t, solver.positions()), 0) << f;
      }
    }
    const std::vector<glm::vec3> p = solver.positions();
    // The middle vertex of the first sheet and the second's vertex beside it.
    const size_t middle = size_t(t.n / 2) * size_t(t.n + 1);
    const float through = p[middle].z - p[t.half + middle].z;
    if (contact) {
      EXPECT_EQ(sheetCrossings(t, p), 0);
      // The vertices are offset along the sheets, which bend a little: about the thickness.
      EXPECT_LT(through, -0.98f * t.options.contactThickness);
      EXPECT_GT(through, -1.2f * t.options.contactThickness);
      EXPECT_GT(solver.contactsPushing(), 0u);
    } else {
      EXPECT_GT(through, 0.6f);  // 0.95 + 0.95 - 1.2 = 0.7 mm through
    }
  }
}

TEST(SpringSolver, ContactNeverActsAtRest) {
  // 1.2 mm apart, thickness 0.5: exactly at rest, bit for bit. With a thickness above the gap
  // the same sheets are pushed apart (the check can fail).
  const TwoSheets t = twoSheets(10, 1.2f);
  for (const float thickness : {0.5f, 1.5f}) {
    SpringModelOptions mo = t.options;
    mo.contactThickness = thickness;
    SpringSolver solver = makeSolver(t.mesh, mo);
    for (int f = 0; f < 30; ++f) solver.advance(1.0f / 30.0f);
    const auto p = solver.positions();
    size_t moved = 0;
    for (size_t i = 0; i < p.size(); ++i) moved += p[i] != t.mesh.positions[i];
    if (thickness < 1.2f) {
      EXPECT_EQ(moved, 0u);
      EXPECT_EQ(solver.kineticEnergy(), 0.0);
      EXPECT_EQ(solver.contactsPushing(), 0u);
    } else {
      EXPECT_EQ(moved, p.size());
    }
  }
}

TEST(SpringSolver, ContactAddsNoEnergy) {
  // Undamped sheets thrown at each other at 60 mm/s each: the energy (kinetic, springs and
  // rest feedback) never rises above what they started with, and they do not pass through each
  // other.
  const TwoSheets t = twoSheets(10, 1.2f);
  SpringSolverOptions so;
  so.damping = 0.0f;
  SpringSolver solver = makeSolver(t.mesh, t.options, so);
  SpringState s = solver.state();
  for (size_t i = 0; i < solver.model().vertexCount(); ++i)
    s.velocity[3 * i + 2] = solver.model().order[i] < t.half ? 60.0f : -60.0f;
  ASSERT_TRUE(solver.setState(s).ok());
  const auto energy = [&] { return solver.kineticEnergy() + solver.springEnergy(); };
  const double initial = energy();
  size_t pushed = 0;
  for (int f = 0; f < 60; ++f) {
    solver.advance(1.0f / 60.0f);
    pushed += solver.contactsPushing();
    EXPECT_LE(energy(), initial * 1.001) << "frame " << f;
    EXPECT_EQ(sheetCrossings(t, solver.positions()), 0) << "frame " << f;
  }
  EXPECT_GT(pushed, 0u);  // they met
}

TEST(SpringSolver, ContactSurfacesAreValidated) {
  TwoSheets t = twoSheets(4, 1.2f);
  SpringModelOptions o = t.options;
  o.contactSecond[0][2] = 999;
  EXPECT_FALSE(buildSpringModel(t.mesh, o).ok());
  for (const float h : {0.0f, -1.0f, std::nanf("")}) {
    o = t.options;
    o.contactThickness = h;
    EXPECT_FALSE(buildSpringModel(t.mesh, o).ok()) << h;
  }
}

TEST(SpringSolver, ContactKeepsTheMassesAndTheStableStepAndCopiesWithTheSolver) {
  // The contact is a velocity filter, not a force: the masses and the step are the springs'.
  const TwoSheets t = twoSheets(8, 1.2f);
  SpringModelOptions without = t.options;
  without.contactFirst.clear();
  SpringSolver plain = makeSolver(t.mesh, without), solver = makeSolver(t.mesh, t.options);
  EXPECT_EQ(solver.model().mass, plain.model().mass);
  EXPECT_EQ(solver.stableTimeStep(), plain.stableTimeStep());
  ASSERT_TRUE(solver.setExternalForces(pressing(t, 400.0f)).ok());
  for (int f = 0; f < 5; ++f) solver.advance(1.0f / 30.0f);
  SpringSolver copy = solver;
  for (int f = 0; f < 10; ++f) {
    solver.advance(1.0f / 30.0f);
    copy.advance(1.0f / 30.0f);
  }
  EXPECT_GT(solver.contactsPushing(), 0u);
  EXPECT_EQ(copy.state(), solver.state());
}

// A triangle of the first contact surface over a larger one of the second, `gap` mm above
// it: top (0, 1, 2) around (0, 0, gap), tilted by `tilt` mm along y; bottom (3, 4, 5) in z = 0.
TwoSheets twoTriangles(float gap, float tilt) {
  TwoSheets t;
  t.mesh.positions = {{-1.0f, -1.0f, gap},  {1.0f, -1.0f, gap},  {0.0f, 1.0f, gap + tilt},
                      {-8.0f, -6.0f, 0.0f}, {8.0f, -6.0f, 0.0f}, {0.0f, 8.0f, 0.0f}};
  t.options.contactFirst = {{0, 1, 2}};
  t.options.contactSecond = {{3, 4, 5}};
  t.mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
  t.half = 3;
  return t;
}

// No rest feedback, no damping: the contact and the triangles' own springs are all there is.
SpringSolverOptions freeFall() {
  SpringSolverOptions so;
  so.damping = 0.0f;
  so.restStiffness = 0.0f;
  so.restNormalStiffness = 0.0f;
  return so;
}

SpringSolver solverWithMasses(const TwoSheets& t, const std::vector<float>& mass,
                              const SpringSolverOptions& so, bool contact = true) {
  SpringModelOptions mo = t.options;
  if (!contact) mo.contactFirst.clear();
  SpringModel model = *buildSpringModel(t.mesh, mo);
  for (size_t i = 0; i < model.vertexCount(); ++i) model.mass[i] = mass[model.order[i]];
  return SpringSolver(std::move(model), so);
}

TEST(SpringSolver, ContactStopsAFallingTriangleAtTheThickness) {
  // A tilted triangle pulled down (1000 mm/s^2) onto one 10^9 times heavier, which does not
  // move: the lowest vertex lands first and the others follow, each stopping at the thickness
  // above the plane z = 0 and never below it.
  const TwoSheets t = twoTriangles(3.0f, 1.0f);
  SpringSolverOptions so = freeFall();
  so.damping = 0.5f;  // the fall's swing about the first landed vertex dies out
  SpringSolver solver = solverWithMasses(t, {0.05f, 0.05f, 0.05f, 5e7f, 5e7f, 5e7f}, so);
  std::vector<glm::vec3> pull(6, glm::vec3(0.0f));
  for (int i = 0; i < 3; ++i) pull[size_t(i)].z = -50.0f;
  ASSERT_TRUE(solver.setExternalForces(pull).ok());
  const float h = t.options.contactThickness;
  float lowest = 1e9f;
  for (int f = 0; f < 120; ++f) {
    solver.advance(1.0f / 60.0f);
    for (int i = 0; i < 3; ++i) lowest = std::min(lowest, solver.positions()[size_t(i)].z);
  }
  const std::vector<glm::vec3> p = solver.positions();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[size_t(i)].z, h, 1e-4f) << i;
  EXPECT_GT(lowest, h - 1e-4f);
  for (int i = 3; i < 6; ++i)
    EXPECT_LT(glm::length(p[size_t(i)] - t.mesh.positions[size_t(i)]), 1e-4f);
  EXPECT_LT(solver.maxSpeed(), 1e-2);
}

TEST(SpringSolver, ContactImpulsesConserveMomentumWithUnequalMasses) {
  // The triangles thrown at each other, every vertex its own mass, nothing else acting: the
  // springs and the contact's impulses are internal, so the total momentum stays what it was;
  // the inelastic impulses take kinetic energy out, and the triangles do not cross.
  const TwoSheets t = twoTriangles(1.0f, 0.0f);
  const std::vector<float> mass = {0.03f, 0.05f, 0.08f, 0.2f, 0.12f, 0.4f};
  SpringSolver solver = solverWithMasses(t, mass, freeFall());
  SpringState s = solver.state();
  for (size_t i = 0; i < 6; ++i)
    s.velocity[3 * i + 2] = solver.model().order[i] < 3 ? -150.0f : 40.0f;
  ASSERT_TRUE(solver.setState(s).ok());
  const auto momentum = [&] {
    const SpringState now = solver.state();
    glm::dvec3 m(0.0);
    for (size_t i = 0; i < 6; ++i)
      for (int d = 0; d < 3; ++d)
        m[d] += double(solver.model().mass[i]) * now.velocity[3 * i + size_t(d)];
    return m;
  };
  const glm::dvec3 before = momentum();
  const double energy = solver.kineticEnergy();
  // Frames of equal stable substeps, each step counted (advance would split the substeps in
  // which the triangles close fast; see
  // SkinQuality.AJawReleasedAtOnceDoesNotCarryOneLipThroughTheOther).
  const int substeps = int(std::ceil(double(1.0f / 60.0f) / double(solver.stableTimeStep())));
  const float dt = (1.0f / 60.0f) / float(substeps);
  size_t pushed = 0;
  for (int f = 0; f < 10; ++f) {
    for (int k = 0; k < substeps; ++k) {
      solver.step(dt);
      pushed += solver.contactsPushing();
    }
    const glm::dvec3 now = momentum();
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(now[d], before[d], 1e-4) << f;
    EXPECT_EQ(sheetCrossings(t, solver.positions()), 0) << f;
  }
  EXPECT_GT(pushed, 0u);
  // The top came down at 190 mm/s relative to the bottom, and stopped the thickness above its
  // plane.
  const std::vector<glm::vec3> p = solver.positions();
  const glm::vec3 normal = glm::normalize(glm::cross(p[4] - p[3], p[5] - p[3]));
  for (size_t i = 0; i < 3; ++i)
    EXPECT_GT(glm::dot(p[i] - p[3], normal), t.options.contactThickness - 1e-3f) << i;
  EXPECT_LT(solver.kineticEnergy(), 0.5 * energy);
  // Without the contact the same throw carries the top through the bottom's plane.
  SpringSolver free = solverWithMasses(t, mass, freeFall(), false);
  ASSERT_TRUE(free.setState(s).ok());
  for (int f = 0; f < 10; ++f) free.advance(1.0f / 60.0f);
  const std::vector<glm::vec3> q = free.positions();
  const glm::vec3 freeNormal = glm::normalize(glm::cross(q[4] - q[3], q[5] - q[3]));
  for (size_t i = 0; i < 3; ++i) EXPECT_LT(glm::dot(q[i] - q[3], freeNormal), 0.0f) << i;
}

TEST(SpringSolver, ContactLeavesPairsThatDoNotComeWithinTheThicknessAlone) {
  // Triangles 0.8 mm apart (within the thickness's reach, not within it), moving apart, or
  // toward each other too slowly to come within 0.5 mm in the frames run: the same bits as
  // without the contact, and no contact acts.
  const TwoSheets t = twoTriangles(0.8f, 0.0f);
  const std::vector<float> mass = {0.03f, 0.05f, 0.08f, 0.2f, 0.12f, 0.4f};
  for (const float speed : {100.0f, 0.0f, -3.0f}) {
    SpringSolver solver = solverWithMasses(t, mass, freeFall());
    SpringSolver free = solverWithMasses(t, mass, freeFall(), false);
    SpringState s = solver.state();
    for (size_t i = 0; i < 6; ++i)
      if (solver.model().order[i] < 3) s.velocity[3 * i + 2] = speed;
    ASSERT_TRUE(solver.setState(s).ok());
    ASSERT_TRUE(free.setState(s).ok());
    for (int f = 0; f < 4; ++f) {
      solver.advance(1.0f / 60.0f);
      free.advance(1.0f / 60.0f);
      EXPECT_EQ(solver.contactsPushing(), 0u) << speed;
    }
    EXPECT_EQ(solver.state(), free.state()) << speed;
  }
  // Faster, they come within it and the contact stops them (the check can fail).
  SpringSolver solver = solverWithMasses(t, mass, freeFall());
  SpringState s = solver.state();
  for (size_t i = 0; i < 6; ++i)
    if (solver.model().order[i] < 3) s.velocity[3 * i + 2] = -30.0f;
  ASSERT_TRUE(solver.setState(s).ok());
  size_t pushed = 0;
  for (int f = 0; f < 4; ++f) {
    solver.advance(1.0f / 60.0f);
    pushed += solver.contactsPushing();
  }
  EXPECT_GT(pushed, 0u);
}

TEST(SpringSolver, StableStepScalesWithSqrtOfMassOverStiffness) {
  const TriMesh mesh = grid(8, 8);
  SpringModelOptions light;
  SpringModelOptions heavy;
  heavy.vertexMass = light.vertexMass * 4.0f;
  const float a = makeSolver(mesh, light).stableTimeStep();
  const float b = makeSolver(mesh, heavy).stableTimeStep();
  EXPECT_NEAR(b / a, 2.0f, 1e-4f);
  SpringSolver s = makeSolver(mesh);
  const StepSummary sum = s.advance(1.0f / 30.0f);
  EXPECT_LE(sum.substep, s.stableTimeStep() * 1.0001f);
  EXPECT_NEAR(sum.substep * sum.substeps, 1.0f / 30.0f, 1e-6f);
}

// A stiff region (3x k on half the sheet) would shrink the stable step by sqrt(3); with its
// masses scaled the step stays near the uniform sheet's, and the equilibrium does not change.
TEST(SpringSolver, MassScalingKeepsTheUniformTimeStepAndTheStatics) {
  const TriMesh mesh = grid(12, 10);
  SpringModelOptions uniform, scaled, unscaled;
  scaled.stiffnessScale.assign(mesh.vertexCount(), 1.0f);
  for (size_t i = 0; i < mesh.vertexCount() / 2; ++i) scaled.stiffnessScale[i] = 3.0f;
  unscaled = scaled;
  unscaled.scaleMassWithStiffness = false;
  SpringSolver a = makeSolver(mesh, uniform), b = makeSolver(mesh, scaled),
               c = makeSolver(mesh, unscaled);
  EXPECT_GT(b.stableTimeStep(), 0.95f * a.stableTimeStep());
  EXPECT_LT(c.stableTimeStep(), 0.65f * a.stableTimeStep());
  std::vector<glm::vec3> f(mesh.vertexCount(), glm::vec3(0.0f));
  f[size_t(4 * 12 + 5)] = {20.0f, -10.0f, 30.0f};
  f[size_t(7 * 12 + 2)] = {-5.0f, 15.0f, 0.0f};
  ASSERT_TRUE(b.setExternalForces(f).ok());
  ASSERT_TRUE(c.setExternalForces(f).ok());
  for (int k = 0; k < 200; ++k) {
    b.advance(1.0f / 30.0f);
    c.advance(1.0f / 30.0f);
  }
  const auto pb = b.positions(), pc = c.positions();
  for (size_t i = 0; i < pb.size(); ++i) EXPECT_LT(glm::length(pb[i] - pc[i]), 1e-3f) << i;
}

TEST(SpringSolver, StaysFiniteAtExtremeSettings) {
  const TriMesh mesh = grid(10, 8);
  struct Case {
    float k, mass, force, frame;
  };
  for (const Case& c : {Case{1e9f, 1e-6f, 1e6f, 1.0f}, Case{1e9f, 1e6f, 1e6f, 1.0f / 240},
                        Case{0.0f, 1e-6f, 1e6f, 1.0f}, Case{1e-3f, 1e-6f, 1e6f, 0.5f}}) {
    SpringModelOptions mo;
    mo.edgeStiffness = mo.bendStiffness = c.k;
    mo.vertexMass = c.mass;
    SpringSolverOptions so;
    so.maxSubsteps = 2000;
    SpringSolver s = makeSolver(mesh, mo, so);
    std::vector<glm::vec3> f(mesh.vertexCount(), glm::vec3(0.0f));
    f[5] = {c.force, -c.force, c.force};
    ASSERT_TRUE(s.setExternalForces(f).ok());
    for (int k = 0; k < 10; ++k) s.advance(c.frame);
    for (const glm::vec3& p : s.positions())
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << c.k;
    // The same with two contact sheets pressed into each other by the force on every vertex
    // (small and few frames: at 1e9 a frame takes the 2000 substeps, each with the contact).
    const TwoSheets t = twoSheets(4, 1.2f);
    SpringModelOptions co = t.options;
    co.edgeStiffness = co.bendStiffness = c.k;
    co.vertexMass = c.mass;
    SpringSolver sheets = makeSolver(t.mesh, co, so);
    ASSERT_TRUE(sheets.setExternalForces(pressing(t, c.force)).ok());
    for (int k = 0; k < 3; ++k) sheets.advance(c.frame);
    for (const glm::vec3& p : sheets.positions())
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << c.k;
  }
  SpringSolver s = makeSolver(mesh);
  std::vector<glm::vec3> f(mesh.vertexCount(), glm::vec3(0.0f));
  f[3].x = std::nanf("");
  EXPECT_FALSE(s.setExternalForces(f).ok());
  EXPECT_FALSE(s.setExternalForces(std::vector<glm::vec3>(3)).ok());
}

TEST(SpringSolver, MirroredForcesGiveMirroredShapes) {
  const int c = 15, r = 9;
  const TriMesh mesh = grid(c, r);
  std::vector<glm::vec3> left(mesh.vertexCount(), glm::vec3(0.0f)), right = left;
  const int j = 4, i = 3;
  left[size_t(j * c + i)] = {-100.0f, 30.0f, 15.0f};
  right[size_t(j * c + (c - 1 - i))] = {100.0f, 30.0f, 15.0f};
  SpringSolver a = makeSolver(mesh), b = makeSolver(mesh);
  ASSERT_TRUE(a.setExternalForces(left).ok());
  ASSERT_TRUE(b.setExternalForces(right).ok());
  for (int f = 0; f < 30; ++f) {
    a.advance(1.0f / 30.0f);
    b.advance(1.0f / 30.0f);
  }
  const auto pa = a.positions(), pb = b.positions();
  float moved = 0.0f;
  for (int jj = 0; jj < r; ++jj)
    for (int ii = 0; ii < c; ++ii) {
      const glm::vec3 p = pa[size_t(jj * c + ii)], q = pb[size_t(jj * c + (c - 1 - ii))];
      EXPECT_NEAR(p.x, -q.x, 1e-3f);
      EXPECT_NEAR(p.y, q.y, 1e-3f);
      EXPECT_NEAR(p.z, q.z, 1e-3f);
      moved = std::max(moved, glm::length(p - mesh.positions[size_t(jj * c + ii)]));
    }
  EXPECT_GT(moved, 0.2f);
}

// The rest feedback is stiffer along the rest normal: with every normal along +z, a uniform
// force moves the sheet by f_t / k_r in the plane and f_n / (k_r + k_n) along z.
TEST(SpringSolver, RestFeedbackIsStifferAlongTheRestNormal) {
  TriMesh mesh = grid(12, 10);
  mesh.normals.assign(mesh.vertexCount(), glm::vec3(0.0f, 0.0f, 1.0f));
  SpringSolverOptions so;
  so.damping = 1.0f;
  SpringSolver solver = makeSolver(mesh, {}, so);
  const glm::vec3 f(0.5f, -1.0f, 2.0f);
  ASSERT_TRUE(solver.setExternalForces(std::vector<glm::vec3>(mesh.vertexCount(), f)).ok());
  for (int k = 0; k < 300; ++k) solver.advance(1.0f / 30.0f);
  const glm::vec3 expected(f.x / so.restStiffness, f.y / so.restStiffness,
                           f.z / (so.restStiffness + so.restNormalStiffness));
  const auto p = solver.positions();
  for (size_t i = 0; i < p.size(); ++i)
    EXPECT_LT(glm::length(p[i] - mesh.positions[i] - expected), 1e-4f);
  // The energy counts the normal feedback: 1/2 k_n (n.d)^2 per vertex on top.
  const double perVertex = 0.5 * so.restStiffness * glm::dot(expected, expected) +
                           0.5 * so.restNormalStiffness * expected.z * expected.z;
  EXPECT_NEAR(solver.springEnergy(), perVertex * double(mesh.vertexCount()),
              1e-3 * perVertex * double(mesh.vertexCount()));
}

TEST(SpringSolver, ResultDoesNotDependOnTheMeshVertexOrder) {
  const TriMesh mesh = grid(12, 9);
  std::vector<uint32_t> perm(mesh.vertexCount());
  std::iota(perm.begin(), perm.end(), 0u);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
  const TriMesh shuffled = shuffledMesh(mesh, 5);
  std::vector<glm::vec3> f(mesh.vertexCount(), glm::vec3(0.0f)), fs = f;
  f[40] = {0.0f, 20.0f, 0.0f};
  fs[perm[40]] = f[40];
  SpringSolver a = makeSolver(mesh), b = makeSolver(shuffled);
  ASSERT_TRUE(a.setExternalForces(f).ok());
  ASSERT_TRUE(b.setExternalForces(fs).ok());
  for (int k = 0; k < 20; ++k) {
    a.advance(1.0f / 30.0f);
    b.advance(1.0f / 30.0f);
  }
  const auto pa = a.positions(), pb = b.positions();
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_LT(glm::length(pa[i] - pb[perm[i]]), 1e-3f);
}

// Hinges (SpringModelOptions::hingeEdges): the signed bending energy 1/2 k (theta - theta0)^2.

TEST(SpringModel, HingesTakeInteriorEdgesWithTheirWingsInTriangleOrder) {
  const TriMesh mesh = grid(7, 5);
  SpringModelOptions mo;
  mo.hingeEdges = interiorEdges(mesh);
  const SpringModel m = *buildSpringModel(mesh, mo);
  ASSERT_EQ(m.hingeCount(), mo.hingeEdges.size());
  ASSERT_EQ(m.hingeFade.size(), 2 * m.hingeCount());
  const auto runs = [&](uint32_t p, uint32_t q, uint32_t w) {  // a triangle p -> q -> w
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k)
        if (t[k] == p && t[(k + 1) % 3] == q && t[(k + 2) % 3] == w) return true;
    return false;
  };
  for (size_t h = 0; h < m.hingeCount(); ++h) {
    std::array<uint32_t, 4> v;
    for (int k = 0; k < 4; ++k) v[k] = m.order[m.hinges[h][k]];
    EXPECT_TRUE(runs(v[0], v[1], v[2])) << h;
    EXPECT_TRUE(runs(v[1], v[0], v[3])) << h;
    EXPECT_FLOAT_EQ(m.hingeStiffness[h], mo.hingeStiffness);
  }
  SpringModelOptions bad;
  bad.hingeEdges = {{0, 1}};  // the grid's border: one triangle
  Expected<SpringModel> border = buildSpringModel(mesh, bad);
  ASSERT_FALSE(border.ok());
  EXPECT_NE(border.error().message.find("hinge edge (0, 1)"), std::string::npos);
  bad.hingeEdges = {{0, 20}};  // not an edge
  EXPECT_FALSE(buildSpringModel(mesh, bad).ok());
  bad.hingeEdges = {{3, 99}};
  EXPECT_FALSE(buildSpringModel(mesh, bad).ok());
  bad = mo;
  bad.hingeStiffness = -1.0f;
  EXPECT_FALSE(buildSpringModel(mesh, bad).ok());
  // A wing with no area at rest (its far vertex on the hinge's line) has no fold angle.
  const std::array<uint32_t, 2> edge = mo.hingeEdges[mo.hingeEdges.size() / 2];
  std::array<uint32_t, 4> wings{};
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] == edge[0] && t[(k + 1) % 3] == edge[1]) wings[2] = t[(k + 2) % 3];
  TriMesh flat = mesh;
  flat.positions[wings[2]] = 0.5f * (mesh.positions[edge[0]] + mesh.positions[edge[1]]);
  bad = SpringModelOptions{};
  bad.hingeEdges = {edge};
  Expected<SpringModel> flatWing = buildSpringModel(flat, bad);
  ASSERT_FALSE(flatWing.ok());
  EXPECT_NE(flatWing.error().message.find("has no area at rest"), std::string::npos)
      << flatWing.error().message;
  EXPECT_NE(flatWing.error().message.find(std::to_string(wings[2])), std::string::npos);
  EXPECT_TRUE(buildSpringModel(mesh, bad).ok());  // the same edge on the unmoved grid
}

// SpringModelOptions::hingeScale: each hinge at its own multiple of hingeStiffness (times its
// ends' stiffness scale, as without it), its mass scaling with it; a scale per edge or none.
TEST(SpringModel, AHingeScaleMultipliesEachHingesStiffness) {
  const TriMesh mesh = grid(7, 5);
  SpringModelOptions mo;
  mo.hingeEdges = interiorEdges(mesh);
  mo.stiffnessScale.assign(mesh.vertexCount(), 1.0f);
  mo.stiffnessScale[mo.hingeEdges[1][0]] = 3.0f;
  for (size_t h = 0; h < mo.hingeEdges.size(); ++h) mo.hingeScale.push_back(0.25f * float(h % 5));
  const SpringModel m = *buildSpringModel(mesh, mo);
  ASSERT_EQ(m.hingeCount(), mo.hingeEdges.size());
  for (size_t h = 0; h < m.hingeCount(); ++h) {
    const uint32_t a = m.order[m.hinges[h][0]], b = m.order[m.hinges[h][1]];
    ASSERT_EQ(std::min(a, b), mo.hingeEdges[h][0]);
    ASSERT_EQ(std::max(a, b), mo.hingeEdges[h][1]);
    const float ends = 0.5f * (mo.stiffnessScale[a] + mo.stiffnessScale[b]);
    EXPECT_FLOAT_EQ(m.hingeStiffness[h], mo.hingeStiffness * mo.hingeScale[h] * ends) << h;
  }
  // Four times the hinges' stiffness: their nodes heavier, so the stable step stays the one
  // without hinges (HingesKeepTheTimeStepWithMassScaling).
  SpringModelOptions stiff = mo, plain = mo;
  for (float& s : stiff.hingeScale) s = 4.0f;
  plain.hingeScale.clear();
  stiff.hingeStiffness = plain.hingeStiffness = 4000.0f;
  const SpringModel ms = *buildSpringModel(mesh, stiff), mp = *buildSpringModel(mesh, plain);
  bool heavier = false;
  for (size_t i = 0; i < ms.vertexCount(); ++i) {
    EXPECT_GE(ms.mass[i], mp.mass[i]) << i;
    heavier |= ms.mass[i] > mp.mass[i];
  }
  EXPECT_TRUE(heavier);
  EXPECT_GE(makeSolver(mesh, stiff).stableTimeStep(), 0.999f * makeSolver(mesh).stableTimeStep());
  SpringModelOptions bad = mo;
  bad.hingeScale.pop_back();
  EXPECT_FALSE(buildSpringModel(mesh, bad).ok());
  bad = mo;
  bad.hingeScale[2] = -1.0f;
  EXPECT_FALSE(buildSpringModel(mesh, bad).ok());
  bad.hingeScale[2] = std::nanf("");
  EXPECT_FALSE(buildSpringModel(mesh, bad).ok());
}

// The step's hinge forces against the energy the solver reports, differentiated numerically:
// with every other force off (no springs, no rest feedback, no damping), one step from rest
// velocity gives v = dt F / m. Returns the energy at p, the largest force component and the
// worst difference.
struct HingeForceError {
  double energy, largest, worst;
};
HingeForceError hingeForceError(const TriMesh& mesh, const std::vector<glm::vec3>& p,
                                SpringModelOptions mo) {
  mo.edgeStiffness = mo.bendStiffness = 0.0f;
  SpringSolverOptions so;
  so.restStiffness = so.restNormalStiffness = so.damping = 0.0f;
  SpringSolver solver = makeSolver(mesh, mo, so);
  const auto energyAt = [&](const std::vector<glm::vec3>& q) {
    EXPECT_TRUE(solver.setPositions(q).ok());
    return solver.springEnergy();
  };
  const double energy = energyAt(p);
  EXPECT_TRUE(
      solver.setState({solver.state().position, std::vector<float>(3 * mesh.vertexCount(), 0.0f)})
          .ok());
  const float dt = 1e-4f;
  solver.step(dt);
  const SpringState after = solver.state();
  const SpringModel& m = solver.model();
  double largest = 0.0, worst = 0.0;
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const uint32_t v = m.order[i];
    for (int c = 0; c < 3; ++c) {
      const double force = double(after.velocity[3 * i + size_t(c)]) * m.mass[i] / dt;
      std::vector<glm::vec3> plus = p, minus = p;
      const float h = 1e-3f;
      plus[v][c] += h;
      minus[v][c] -= h;
      const double numeric =
          -(energyAt(plus) - energyAt(minus)) / (double(plus[v][c]) - double(minus[v][c]));
      largest = std::max(largest, std::abs(numeric));
      worst = std::max(worst, std::abs(force - numeric));
    }
  }
  return {energy, largest, worst};
}

TEST(SpringSolver, HingeForcesAreMinusTheGradientOfTheHingeEnergy) {
  const TriMesh mesh = grid(6, 5);
  SpringModelOptions mo;
  mo.hingeEdges = interiorEdges(mesh);
  mo.hingeStiffness = 50.0f;
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<glm::vec3> p = mesh.positions;
  for (glm::vec3& q : p) q += glm::vec3(0.3f * u(rng), 0.3f * u(rng), 0.8f * u(rng));
  const auto [energy, largest, worst] = hingeForceError(mesh, p, mo);
  ASSERT_GT(energy, 1.0);
  EXPECT_GT(largest, 10.0);
  EXPECT_LT(worst, 2e-3 * largest);
}

// A wing squashed toward the edge, below its fade (a tenth of its rest |n|^2): the weighted
// energy's gradient is still the force, so the hinge stays conservative; a flattened wing
// (zero area) gives no force and no NaN.
TEST(SpringSolver, AHingeWithACollapsingWingStaysConservative) {
  TriMesh mesh;
  mesh.positions = {{0, 0, 0}, {0, 2, 0}, {-1.5f, 1, 0.6f}, {1.5f, 1, 0.6f}};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}};
  SpringModelOptions mo;
  mo.hingeEdges = {{0, 1}};
  mo.hingeStiffness = 50.0f;
  const SpringModel model = *buildSpringModel(mesh, mo);
  const auto wingA2 = [](const std::vector<glm::vec3>& q) {  // |(x1 - x0) x (a - x0)|^2
    const glm::vec3 n = glm::cross(q[1] - q[0], q[2] - q[0]);
    return glm::dot(n, n);
  };
  ASSERT_NEAR(model.hingeFade[0], 0.1f * wingA2(mesh.positions), 1e-5f);
  for (const float height : {0.45f, 0.3f, 0.15f}) {  // rest 1.62, fade at 0.51
    std::vector<glm::vec3> p = mesh.positions;
    p[2] = {-height * 0.8f, 1.3f, -height * 0.6f};
    p[3] = {1.2f, 0.9f, -0.9f};
    ASSERT_LT(wingA2(p), model.hingeFade[0]) << height;
    const auto [energy, largest, worst] = hingeForceError(mesh, p, mo);
    EXPECT_GT(energy, 0.1) << height;
    EXPECT_GT(largest, 0.5) << height;
    EXPECT_LT(worst, 2e-3 * largest) << height;
  }
  SpringModelOptions hingeOnly = mo;
  hingeOnly.edgeStiffness = hingeOnly.bendStiffness = 0.0f;
  SpringSolverOptions so;
  so.restStiffness = so.restNormalStiffness = 0.0f;
  SpringSolver s = makeSolver(mesh, hingeOnly, so);
  std::vector<glm::vec3> flat = mesh.positions;
  flat[2] = {0.0f, 1.4f, 0.0f};  // on the edge
  ASSERT_TRUE(s.setPositions(flat).ok());
  EXPECT_EQ(s.springEnergy(), 0.0);
  s.step(1e-3f);
  for (float v : s.state().velocity) EXPECT_EQ(v, 0.0f);
}

// Two triangles creased by theta0 about their shared edge, and the same crease folded the other
// way (the wings mirrored through the edge's plane): every spring has its rest length in both,
// so only the hinge tells them apart, by 1/2 k (2 theta0)^2, and it unfolds the second.
TEST(SpringSolver, AHingeTellsACreaseFromTheSameCreaseFoldedTheOtherWay) {
  TriMesh mesh;
  mesh.positions = {{0, 0, 0}, {0, 2, 0}, {-1.5f, 1, 0.6f}, {1.5f, 1, 0.6f}};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}};
  const glm::vec3 nA =
      glm::cross(mesh.positions[1] - mesh.positions[0], mesh.positions[2] - mesh.positions[0]);
  const glm::vec3 nB =
      glm::cross(mesh.positions[3] - mesh.positions[0], mesh.positions[1] - mesh.positions[0]);
  const double theta0 = std::acos(glm::dot(nA, nB) / (glm::length(nA) * glm::length(nB)));
  ASSERT_GT(theta0, 0.5);
  SpringModelOptions mo;
  mo.hingeStiffness = 30.0f;
  SpringSolverOptions so;
  so.restStiffness = so.restNormalStiffness = 0.0f;
  std::vector<glm::vec3> folded = mesh.positions;
  folded[2].z = folded[3].z = -0.6f;
  for (const bool hinge : {false, true}) {
    mo.hingeEdges.clear();
    if (hinge) mo.hingeEdges = {{0, 1}};
    SpringSolver s = makeSolver(mesh, mo, so);
    ASSERT_TRUE(s.setPositions(folded).ok());
    const double expected = hinge ? 0.5 * mo.hingeStiffness * (2 * theta0) * (2 * theta0) : 0.0;
    EXPECT_NEAR(s.springEnergy(), expected, 1e-4 * (1.0 + expected)) << hinge;
    for (int f = 0; f < 120; ++f) s.advance(1.0f / 30.0f);
    const std::vector<glm::vec3> q = s.positions();
    // Unfolded: the wings are on the side of their rest crease again (the sheet may have moved
    // as a whole, nothing ties it down here).
    const float side = glm::dot(glm::cross(q[1] - q[0], q[2] - q[0]), q[3] - q[0]);
    const float restSide = glm::dot(nA, mesh.positions[3] - mesh.positions[0]);
    if (hinge) {
      EXPECT_GT(side * restSide, 0.0f);
      EXPECT_LT(s.springEnergy(), 1e-3 * expected);
    } else {
      EXPECT_LT(side * restSide, 0.0f);  // the bending springs keep it folded the other way
    }
  }
}

// Hinges would raise the stiffest node's bound; their nodes get the mass that keeps the step
// (the statics do not change), and without mass scaling the step shrinks to stay stable.
TEST(SpringSolver, HingesKeepTheTimeStepWithMassScaling) {
  const TriMesh mesh = grid(12, 10);
  SpringModelOptions hinged;
  hinged.hingeEdges = interiorEdges(mesh);
  hinged.hingeStiffness = 400.0f;
  SpringModelOptions unscaled = hinged;
  unscaled.scaleMassWithStiffness = false;
  const float plain = makeSolver(mesh).stableTimeStep();
  EXPECT_GE(makeSolver(mesh, hinged).stableTimeStep(), 0.999f * plain);
  EXPECT_LT(makeSolver(mesh, unscaled).stableTimeStep(), 0.9f * plain);
}

}  // namespace
}  // namespace mimic
