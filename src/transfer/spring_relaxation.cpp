#include "mimic/transfer/spring_relaxation.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <set>
#include <utility>

#include <glm/geometric.hpp>

namespace mimic {

namespace {

bool finite(const glm::dvec2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}

double springK(const SpringMesh& mesh, size_t s, double fallback) {
  return mesh.stiffness.empty() ? fallback : mesh.stiffness[s];
}

Status checkInputs(const SpringMesh& mesh, const std::vector<FixedNode>& fixed,
                   const RelaxationState& state, const RelaxationOptions& options) {
  std::string why;
  if (!options.validate(&why)) return Error{"relaxation options: " + why};
  if (mesh.restLengths.size() != mesh.springs.size())
    return Error{"spring mesh: " + std::to_string(mesh.restLengths.size()) + " rest lengths for " +
                 std::to_string(mesh.springs.size()) + " springs"};
  if (!mesh.stiffness.empty() && mesh.stiffness.size() != mesh.springs.size())
    return Error{"spring mesh: stiffness array does not match the springs"};
  for (size_t s = 0; s < mesh.springs.size(); ++s) {
    const auto [a, b] = mesh.springs[s];
    if (a >= mesh.nodeCount || b >= mesh.nodeCount || a == b)
      return Error{"spring mesh: spring " + std::to_string(s) + " joins invalid nodes"};
    if (!std::isfinite(mesh.restLengths[s]) || mesh.restLengths[s] < 0.0)
      return Error{"spring mesh: spring " + std::to_string(s) + " has an invalid rest length"};
    const double k = springK(mesh, s, options.stiffness);
    if (!std::isfinite(k) || k < 0.0)
      return Error{"spring mesh: spring " + std::to_string(s) + " has an invalid stiffness"};
  }
  for (const FixedNode& f : fixed) {
    if (f.node >= mesh.nodeCount)
      return Error{"fixed node " + std::to_string(f.node) + " is not a node of the mesh"};
    if (!finite(f.target))
      return Error{"fixed node " + std::to_string(f.node) + " has a non-finite target"};
  }
  if (state.positions.size() != mesh.nodeCount)
    return Error{"relaxation state: " + std::to_string(state.positions.size()) + " positions for " +
                 std::to_string(mesh.nodeCount) + " nodes"};
  if (!state.velocities.empty() && state.velocities.size() != mesh.nodeCount)
    return Error{"relaxation state: velocities do not match the nodes"};
  for (size_t i = 0; i < state.positions.size(); ++i)
    if (!finite(state.positions[i]) || (!state.velocities.empty() && !finite(state.velocities[i])))
      return Error{"relaxation state: node " + std::to_string(i) + " is not finite"};
  return Status::success();
}

// Spring forces (eq. 8 without the damping term) into `forces`. Written on scalars: this is
// the inner loop of the relaxation, and unoptimised builds do not inline glm's operators.
void springForces(const SpringMesh& mesh, const std::vector<glm::dvec2>& p, double k0,
                  std::vector<glm::dvec2>& forces) {
  std::fill(forces.begin(), forces.end(), glm::dvec2(0.0));
  const bool uniform = mesh.stiffness.empty();
  const size_t count = mesh.springs.size();
  for (size_t s = 0; s < count; ++s) {
    const uint32_t a = mesh.springs[s][0], b = mesh.springs[s][1];
    const double dx = p[b].x - p[a].x, dy = p[b].y - p[a].y;
    const double len = std::sqrt(dx * dx + dy * dy);
    if (len < 1e-12) continue;  // coincident ends: no direction to push along
    const double c = (uniform ? k0 : mesh.stiffness[s]) * (len - mesh.restLengths[s]) / len;
    forces[a].x += c * dx;
    forces[a].y += c * dy;
    forces[b].x -= c * dx;
    forces[b].y -= c * dy;
  }
}

}  // namespace

bool RelaxationOptions::validate(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(mass > 0.0) || !std::isfinite(mass)) return bad("mass must be finite and > 0");
  if (!(stiffness > 0.0) || !std::isfinite(stiffness))
    return bad("stiffness must be finite and > 0");
  if (!(dampingRatio > 0.0) || !(dampingRatio <= 1.0)) return bad("dampingRatio must be in (0, 1]");
  if (!(timeStepFactor > 0.0) || !(timeStepFactor < 1.0))
    return bad("timeStepFactor must be in (0, 1)");
  if (!(speedTolerance > 0.0) || !std::isfinite(speedTolerance))
    return bad("speedTolerance must be finite and > 0");
  if (!(forceTolerance > 0.0) || !std::isfinite(forceTolerance))
    return bad("forceTolerance must be finite and > 0");
  if (maxIterations < 0) return bad("maxIterations must be >= 0");
  return true;
}

SpringMesh springMeshFromTriangles(const std::vector<glm::dvec2>& rest,
                                   const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::set<std::pair<uint32_t, uint32_t>> edges;
  for (const auto& t : triangles)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = t[size_t(e)], b = t[size_t((e + 1) % 3)];
      edges.emplace(std::min(a, b), std::max(a, b));
    }
  SpringMesh mesh;
  mesh.nodeCount = rest.size();
  for (const auto& [a, b] : edges) {
    assert(a < rest.size() && b < rest.size());
    mesh.springs.push_back({a, b});
    mesh.restLengths.push_back(glm::length(rest[b] - rest[a]));
  }
  return mesh;
}

SpringMesh springMeshFromGrid(const std::vector<glm::dvec2>& rest, int columns, int rows) {
  assert(columns >= 1 && rows >= 1 && rest.size() == size_t(columns) * size_t(rows));
  SpringMesh mesh;
  mesh.nodeCount = rest.size();
  auto add = [&](int c0, int r0, int c1, int r1) {
    const uint32_t a = uint32_t(c0 + columns * r0), b = uint32_t(c1 + columns * r1);
    mesh.springs.push_back({a, b});
    mesh.restLengths.push_back(glm::length(rest[b] - rest[a]));
  };
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < columns; ++c) {
      if (c + 1 < columns) add(c, r, c + 1, r);
      if (r + 1 < rows) add(c, r, c, r + 1);
      if (c + 1 < columns && r + 1 < rows) {
        add(c, r, c + 1, r + 1);
        add(c + 1, r, c, r + 1);
      }
    }
  return mesh;
}

double springEnergy(const SpringMesh& mesh, const std::vector<glm::dvec2>& p,
                    double defaultStiffness) {
  double e = 0.0;
  for (size_t s = 0; s < mesh.springs.size(); ++s) {
    const auto [a, b] = mesh.springs[s];
    const double stretch = glm::length(p[b] - p[a]) - mesh.restLengths[s];
    e += 0.5 * springK(mesh, s, defaultStiffness) * stretch * stretch;
  }
  return e;
}

std::vector<glm::dvec2> initialGuess(const std::vector<glm::dvec2>& rest,
                                     const std::vector<FixedNode>& fixed) {
  std::vector<glm::dvec2> out = rest;
  if (fixed.empty()) return out;
  for (size_t i = 0; i < rest.size(); ++i) {
    glm::dvec2 sum(0.0);
    double wsum = 0.0;
    for (const FixedNode& f : fixed) {
      const glm::dvec2 d = rest[i] - rest[f.node];
      const double d2 = glm::dot(d, d);
      const double w = 1.0 / std::max(d2, 1e-24);
      sum += w * (f.target - rest[f.node]);
      wsum += w;
    }
    out[i] = rest[i] + sum / wsum;
  }
  for (const FixedNode& f : fixed) out[f.node] = f.target;
  return out;
}

Expected<RelaxationSummary> relaxSprings(const SpringMesh& mesh,
                                         const std::vector<FixedNode>& fixed,
                                         RelaxationState& state, const RelaxationOptions& options) {
  Status ok = checkInputs(mesh, fixed, state, options);
  if (!ok) return ok.error();
  const size_t n = mesh.nodeCount;
  if (state.velocities.empty()) state.velocities.assign(n, glm::dvec2(0.0));
  std::vector<char> isFixed(n, 0);
  for (const FixedNode& f : fixed) {
    isFixed[f.node] = 1;
    state.positions[f.node] = f.target;
    state.velocities[f.node] = glm::dvec2(0.0);
  }

  RelaxationSummary summary;
  const double m = options.mass;
  std::vector<double> kSum(n, 0.0);
  double kMax = 0.0, lengthSum = 0.0;
  for (size_t s = 0; s < mesh.springs.size(); ++s) {
    const double k = springK(mesh, s, options.stiffness);
    kSum[mesh.springs[s][0]] += k;
    kSum[mesh.springs[s][1]] += k;
    kMax = std::max(kMax, k);
    lengthSum += mesh.restLengths[s];
  }
  double kNodeMax = 0.0;
  for (double k : kSum) kNodeMax = std::max(kNodeMax, k);
  summary.meanRestLength = mesh.springs.empty() ? 0.0 : lengthSum / double(mesh.springs.size());
  summary.initialEnergy = springEnergy(mesh, state.positions, options.stiffness);
  summary.finalEnergy = summary.initialEnergy;
  summary.converged = true;
  summary.reason = "converged";
  if (kNodeMax <= 0.0 || summary.meanRestLength <= 0.0) return summary;  // nothing can move

  const double omegaMax = std::sqrt(4.0 * kNodeMax / m);
  const double dt = options.timeStepFactor * 2.0 / omegaMax;
  const double h = options.dampingRatio * 2.0 * m * omegaMax;
  summary.timeStep = dt;
  summary.damping = h;
  const double speedLimit = options.speedTolerance * summary.meanRestLength;
  const double forceLimit = options.forceTolerance * kMax * summary.meanRestLength;

  std::vector<glm::dvec2> forces(n);
  auto measure = [&] {
    double maxStep = 0.0, maxForce = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (isFixed[i]) continue;
      const glm::dvec2 v = state.velocities[i], f = forces[i];
      maxStep = std::max(maxStep, std::sqrt(v.x * v.x + v.y * v.y) * dt);
      maxForce = std::max(maxForce, std::sqrt(f.x * f.x + f.y * f.y));
    }
    summary.maxSpeedStep = maxStep;
    summary.maxForce = maxForce;
    return maxStep < speedLimit && maxForce < forceLimit;
  };

  springForces(mesh, state.positions, options.stiffness, forces);
  int it = 0;
  bool done = measure();
  while (!done && it < options.maxIterations) {
    const double a = dt / m;
    for (size_t i = 0; i < n; ++i) {
      if (isFixed[i]) continue;
      glm::dvec2& v = state.velocities[i];
      v.x += a * (forces[i].x - h * v.x);
      v.y += a * (forces[i].y - h * v.y);
      state.positions[i].x += dt * v.x;
      state.positions[i].y += dt * v.y;
    }
    ++it;
    springForces(mesh, state.positions, options.stiffness, forces);
    done = measure();
  }
  summary.iterations = it;
  summary.finalEnergy = springEnergy(mesh, state.positions, options.stiffness);
  summary.converged = done;
  summary.reason = done ? "converged" : "maximum iterations reached";
  return summary;
}

}  // namespace mimic
