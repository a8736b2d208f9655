#pragma once
// Contact between the two surfaces of a spring model (SpringModel::contactFirst/Second), such
// as the two lips: they are kept `thickness` apart, so that they never pass through each other.
// Internal to mimic_core; the solver runs it before each step (docs/muscles.md, "Contact
// between the lips").
//
// Pairs: a vertex of one surface and its closest point on the other (the nearest of its
// candidate triangles: one pair per vertex and side), and an edge of one surface and an edge
// of the other, for the crossings no vertex sees, weighted by a fade to 0 toward either edge's
// ends (there the closest points become a vertex's, which its own pair already pushes). d is
// the distance of the two closest points, n their unit difference, w the closest points'
// barycentric weights on the pair's (up to four) vertices, signed (+ on the first point's).
//
// Penalty: E = sum k/2 (h - d)^2 over the pairs with d < h, force w_i k (h - d) n on vertex i:
// minus E's gradient, and momentum is conserved. Where a vertex's |w| over all pushing pairs
// would sum above kMaxWeight, its pairs are scaled down to it, so the contact adds at most
// 2 kMaxWeight k to the vertex's Gershgorin row; the solver gives the contact vertices the mass
// for it, and its stable step counts it.
//
// Velocity filter: a pair whose normal speed w.v, plus what the external forces add to it in
// the step, would close more than half its distance in the step gets an inelastic impulse
// along n that slows it to that, at most to a standstill (Bridson et al. 2002's repulsion,
// without the push): a lip thrown at the other faster than the penalty can stop it in one step
// would cross within the step. An inelastic impulse only takes kinetic energy out.
//
// Broad phase: a Verlet list. Candidate pairs within h + margin are gathered on a uniform grid
// and kept while the largest move of a contact vertex since then, twice over, plus the step's
// largest approach (twice the fastest contact vertex's speed times dt) stays within the margin:
// until then every pair that could come within h, or meet in the step, is on the list. The
// margin is h, or twice the approach where the lips move faster.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mimic/sim/spring_solver.h"

namespace mimic {

class SpringContact {
 public:
  static constexpr double kMaxWeight = 4.0;  // see above

  // Precondition: the model has contact surfaces and a positive thickness.
  explicit SpringContact(const SpringModel& model);

  // Before a step of dt from positions `x` with velocities `v` (the solver's layout: four
  // floats per vertex, internal order): slows every pair of the two surfaces that would close
  // more than half its distance in the step (an inelastic impulse along the pair's normal), and
  // adds the penalty forces to `external`, remembering the values it replaced.
  void beforeStep(const float* x, float* v, float* external, float dt);
  // Puts back what addForces() replaced.
  void restore(float* external);

  double energy(const float* x) const;
  size_t pushing() const { return pushing_; }

 private:
  struct Pair {
    uint32_t a, b;  // VT: the vertex, the triangle (both local); EE: the two edges
  };
  struct Contact {
    std::array<uint32_t, 4> v;  // local vertices
    std::array<double, 4> w;    // signed weights: the force on v[i] is w[i] f n
    double distance;            // d, in (0, limit)
    std::array<double, 3> n;    // unit, from the second point toward the first
    double share = 1.0;         // an edge contact's fade toward the edges' ends
  };

  void gather(const float* x, std::vector<double>& out) const;
  double largestMove() const;  // since the last rebuild
  double largestSpeed() const;
  void rebuild();
  // The contacts closer than `limit` at positions p.
  void contacts(const std::vector<double>& p, double limit, std::vector<Contact>& out) const;
  void filterVelocities(float* v, const float* external, double dt);

  // Local vertices 0..L-1: global_[l] the solver's vertex; triangles and edges in local indices,
  // the first surface's, then the second's.
  std::vector<uint32_t> global_;
  std::vector<std::array<uint32_t, 3>> tris_[2];
  std::vector<std::array<uint32_t, 2>> edges_[2];
  std::vector<uint32_t> verts_[2];  // the local vertices of each surface's triangles
  double h_ = 0.0, k_ = 0.0, margin_ = 0.0;

  std::vector<double> pos_, built_;  // current and at the last rebuild, 3 per local vertex
  std::vector<double> vel_, invMass_;
  std::vector<double> pushed_;  // the external forces at the step's start, 3 per local vertex
  bool valid_ = false;
  // Candidates from the last rebuild: per vertex of side s, triangles of the other side
  // (CSR over verts_[s]); edge pairs (first, second).
  std::vector<uint32_t> vtStart_[2], vtTri_[2];
  std::vector<Pair> ee_;

  // Scratch, kept to avoid allocations per step.
  std::vector<Contact> contacts_;
  std::vector<double> weightSum_, force_;
  std::vector<uint32_t> touched_;
  std::vector<std::array<float, 3>> saved_;
  size_t pushing_ = 0;
};

}  // namespace mimic
