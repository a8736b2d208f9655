#pragma once
// Contact between the two surfaces of a spring model (SpringModel::contactFirst/Second), such
// as the two lips: they are kept `thickness` apart, so that they never pass through each other.
// Internal to mimic_core; the solver runs it around each step (docs/muscles.md, "Contact
// between the lips").
//
// Pairs: a vertex of one surface and its closest point on the other (the nearest of its
// candidate triangles: one pair per vertex and side), and an edge of one surface and an edge
// of the other, for the crossings no vertex sees (where their closest points are inside both
// edges; at an end they are a vertex's, which its own pair sees). d is the distance of the
// two closest points at the step's start, n their unit difference, w the closest points'
// barycentric weights on the pair's (up to four) vertices, signed (+ on the first point's),
// so that the pair's normal speed is u = sum_i w_i v_i.n.
//
// The filter (Bridson, Fedkiw & Anderson 2002, "Robust treatment of collisions, contact and
// friction for cloth animation", sections 7.1 and 7.2), after the step's velocity update and
// before its position update (the solver's step wrote P + dt v; the filter moves the vertices
// it changes to P + dt v' from the step's start, P and the pairs being the step's start's). A
// pair that would end the step closer than h, u dt < -(d - h), gets the inelastic impulse
// J = (u* - u) / sum_i w_i^2 / m_i along n, v_i += w_i J n / m_i, which brings u to
// u* = -(d - h) / dt exactly (to 0 for d <= h): it ends the step at h. sum_i w_i = 0, so the
// pair's momentum does not change, and it only takes kinetic energy out. With it, Coulomb
// friction: the pair's relative tangential velocity falls by at most kFriction (u* - u), the
// same distribution along the tangential direction. A pair already closer than h is moved
// apart, for this step's positions only (not its velocities), until its normal displacement
// reaches kPush (h - d): a fraction of the overlap, at most kPush h. Pairs share vertices:
// kPasses Gauss-Seidel passes over them, stopping early when one changes nothing. None of it is
// a force, so none enters the stable step; a step in which no pair comes within h is left
// exactly as the solver computed it.
//
// Broad phase: a Verlet list. Candidate pairs within h + margin are gathered on a uniform grid
// and kept while the largest move of a contact vertex since then, twice over, plus the step's
// largest approach (twice the fastest contact vertex's speed times dt) stays within the margin:
// until then every pair that could come within h in the step is on the list. The margin is h,
// or twice the approach where the lips move faster.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mimic/sim/spring_solver.h"

namespace mimic {

class SpringContact {
 public:
  static constexpr int kPasses = 4;     // see above
  static constexpr double kPush = 0.1;  // see above
  // Without friction the pressed lips never came to rest (the pucker at 1.5 on the default face
  // still at 0.30 mm/s after 4 s, the lips' middle cycling against each other); 0.5 folded 2
  // triangles of the coarse transferred face's lower lip under the pucker at 1.5
  // (docs/muscles.md).
  static constexpr double kFriction = 0.3;

  // Precondition: the model has contact surfaces and a positive thickness.
  explicit SpringContact(const SpringModel& model);

  // Before a step, from positions `x` (the solver's layout: four floats per vertex, internal
  // order): remembers the contact vertices' positions at the step's start.
  void beforeStep(const float* x);
  // After the step of dt, which wrote positions `x` and velocities `v`: the filter (above).
  void afterStep(float* x, float* v, float dt);

  // Into how many equal parts a step of dt from positions `x` and velocities `v` (the solver's
  // layout) is split: 1 unless the surfaces may close by more than h in it (2 v_max dt > h, v_max
  // the fastest contact vertex) while a pair, closing at its present normal speed, would come
  // within h in it; then enough parts that each closes by at most h. The filter judges a pair by
  // its closest points and normal speed at the step's start, which tells where one surface is going
  // only while the step moves it less than the thickness: a lip flung back by a released jaw (2,000
  // mm/s, 10 mm a substep) went through the other one and stayed caught behind it
  // (docs/muscles.md).
  int splits(const float* x, const float* v, float dt);

  // The contacts the last step's filter stopped or pushed apart.
  size_t pushing() const { return pushing_; }

 private:
  struct Pair {
    uint32_t a, b;  // VT: the vertex, the triangle (both local); EE: the two edges
  };
  struct Contact {
    std::array<uint32_t, 4> v;  // local vertices
    std::array<double, 4> w;    // signed weights: the impulse on v[i] is w[i] J n
    double distance;            // d, in (0, limit)
    std::array<double, 3> n;    // unit, from the second point toward the first
    double reach;               // sum_i w_i^2 / m_i
  };

  void gather(const float* x, std::vector<double>& out) const;
  double largestMove() const;  // since the last rebuild
  double largestSpeed() const;
  void rebuild();
  // The contacts closer than `limit` at positions p.
  void contacts(const std::vector<double>& p, double limit, std::vector<Contact>& out) const;
  // Normal speed of contact c in velocities u (3 per local vertex).
  double normalSpeed(const Contact& c, const std::vector<double>& u) const;
  void applyImpulse(const Contact& c, double impulse, std::vector<double>& u) const;
  // Slows contact c's relative tangential velocity (in vel_) by at most `limit`.
  void applyFriction(const Contact& c, double limit);
  // The Gauss-Seidel passes; whether any pair changed.
  bool filter(double dt);

  // Local vertices 0..L-1: global_[l] the solver's vertex; triangles and edges in local indices,
  // the first surface's, then the second's.
  std::vector<uint32_t> global_;
  std::vector<std::array<uint32_t, 3>> tris_[2];
  std::vector<std::array<uint32_t, 2>> edges_[2];
  std::vector<uint32_t> verts_[2];  // the local vertices of each surface's triangles
  double h_ = 0.0, margin_ = 0.0;

  std::vector<double> pos_, built_;  // at the step's start and at the last rebuild, 3 per local
  std::vector<double> vel_, invMass_;
  std::vector<double> push_;  // the pushes apart, as velocities for this step's positions only
  bool valid_ = false;
  // Candidates from the last rebuild: per vertex of side s, triangles of the other side
  // (CSR over verts_[s]); edge pairs (first, second).
  std::vector<uint32_t> vtStart_[2], vtTri_[2];
  std::vector<Pair> ee_;

  // Scratch, kept to avoid allocations per step.
  std::vector<Contact> contacts_;
  std::vector<uint8_t> acted_;  // per contact
  std::vector<double> before_;  // the step's velocities, before the filter
  size_t pushing_ = 0;
};

}  // namespace mimic
