#pragma once
// Spring relaxation of a flattened mesh (Viaud & Yahia 1992, section 3.2, eq. 8), the step
// that carries the reference mask onto a new face once its characteristic points have been
// moved onto the new face's (flattened) landmarks.
//
// A SpringMesh is a set of 2D nodes (mm, chart coordinates (s, h)) joined by springs with
// rest lengths |P0i P0j| taken from the reference flattened mesh. Some nodes are fixed at
// target positions; the others move under eq. 8:
//
//   m a_i = sum_j k_ij (|PiPj| - |P0iP0j|) PiPj / |PiPj| - h v_i
//
// integrated explicitly with symplectic Euler (v += dt a; P += dt v). The time step comes from
// the stiffest node: omega_max^2 <= max_i (4 / m) sum_j k_ij (Gershgorin bound on M^-1 K), and
// dt = timeStepFactor * 2 / omega_max, which keeps the undamped scheme stable for
// timeStepFactor < 1. The damping h defaults to dampingRatio times the critical damping of
// the stiffest mode, 2 m omega_max.
//
// Stopping test, relative to the mesh's mean rest length L (so it does not depend on the mesh's
// size): converged when the largest per-step displacement of a free node, max |v_i| dt, is
// below speedTolerance * L and the largest residual spring force on a free node is below
// forceTolerance * k_max * L. Otherwise the run stops after maxIterations and says so.
//
// The state (positions and velocities) belongs to the caller, so a run can restart from a
// previous one: the test is checked before the first step, so a converged state returns at
// once with zero iterations. initialGuess() gives a good starting state: every free node moved
// by the inverse-distance-weighted (Shepard, power 2) interpolation of the fixed nodes'
// displacements, which already puts a smoothly deformed mesh close to its equilibrium.
//
// Errors (Expected): invalid options, springs indexing missing nodes or joining a node to
// itself, non-finite or negative rest lengths or stiffnesses, fixed node indices out of range,
// non-finite positions or targets, a state whose size does not match the mesh.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "mimic/util/expected.h"

namespace mimic {

struct SpringMesh {
  size_t nodeCount = 0;
  std::vector<std::array<uint32_t, 2>> springs;
  std::vector<double> restLengths;  // per spring, mm
  std::vector<double> stiffness;    // per spring k_ij; empty: RelaxationOptions::stiffness
};

// Springs along the edges of `triangles` (each edge once) with rest lengths from `rest`.
SpringMesh springMeshFromTriangles(const std::vector<glm::dvec2>& rest,
                                   const std::vector<std::array<uint32_t, 3>>& triangles);
// A columns x rows grid (node c + columns * r) with springs along rows, columns and both
// diagonals of every cell, rest lengths from `rest`.
SpringMesh springMeshFromGrid(const std::vector<glm::dvec2>& rest, int columns, int rows);

struct FixedNode {
  uint32_t node = 0;
  glm::dvec2 target{0.0};
};

struct RelaxationOptions {
  double mass = 1.0;            // m, per node
  double stiffness = 1.0;       // k_ij where the mesh gives none
  double dampingRatio = 0.05;   // h / (2 m omega_max); see the contract
  double timeStepFactor = 0.9;  // dt = factor * 2 / omega_max, in (0, 1)
  double speedTolerance = 1e-7;
  double forceTolerance = 1e-6;
  int maxIterations = 200000;

  bool validate(std::string* error) const;
};

struct RelaxationState {
  std::vector<glm::dvec2> positions;   // mm
  std::vector<glm::dvec2> velocities;  // mm per unit time; empty means at rest
};

struct RelaxationSummary {
  int iterations = 0;
  double timeStep = 0.0;
  double damping = 0.0;         // h actually used
  double meanRestLength = 0.0;  // L, mm
  double initialEnergy = 0.0;   // sum 1/2 k (|PiPj| - |P0iP0j|)^2 at the start (fixed nodes placed)
  double finalEnergy = 0.0;
  double maxSpeedStep = 0.0;  // max |v| dt at the end, mm
  double maxForce = 0.0;      // max residual force on a free node at the end
  bool converged = false;
  std::string reason;  // "converged" or "maximum iterations reached"
};

// Spring energy of the positions.
double springEnergy(const SpringMesh& mesh, const std::vector<glm::dvec2>& positions,
                    double defaultStiffness = 1.0);

// The positions moved by the interpolated displacements of the fixed nodes (see the contract);
// fixed nodes land exactly on their targets.
std::vector<glm::dvec2> initialGuess(const std::vector<glm::dvec2>& rest,
                                     const std::vector<FixedNode>& fixed);

// Relaxes `state` in place: fixed nodes are set to their targets with zero velocity first.
Expected<RelaxationSummary> relaxSprings(const SpringMesh& mesh,
                                         const std::vector<FixedNode>& fixed,
                                         RelaxationState& state,
                                         const RelaxationOptions& options = {});

}  // namespace mimic
