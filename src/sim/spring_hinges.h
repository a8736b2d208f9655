#pragma once
// Signed dihedral hinges for the spring solver (internal to mimic_core; see SpringModel::hinges).
//
// A bending spring joins the two vertices opposite an edge, so a crease folded the other way,
// which has the same length, feels no force: a lip's free edge that snaps over can stay there.
// A hinge measures the signed angle theta between its two triangles' normals (about the shared
// edge, positive when the wings fold toward their normals' back) and stores the energy
//   E = 1/2 k (theta - theta0)^2
// with theta - theta0 taken in (-pi, pi], so the crease folded the other way costs energy.
// Hinge (e0, e1, a, b): the shared edge e0 e1, wing a in triangle (e0, e1, a) and wing b in
// (e1, e0, b), both counter-clockwise from the front. With e = x1 - x0, nA = e x (a - x0),
// nB = (b - x0) x e, theta = atan2((nA x nB).e / |e|, nA.nB), and (Bridson et al. 2003)
//   dtheta/da = -|e| nA / |nA|^2,  dtheta/db = -|e| nB / |nB|^2,
//   dtheta/dx0 = -(1 - sA) dtheta/da - (1 - sB) dtheta/db,  dtheta/dx1 = -sA dtheta/da - sB
//   dtheta/db,
// where sA = (a - x0).e / |e|^2 is where a projects onto the edge (sB likewise).
// A triangle that collapses would make 1 / |nA| unbounded: |nA|^2 is floored at a hundredth of
// its rest value (the wing's height at a tenth of its rest height), which bounds the force.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mimic/geometry/mesh.h"
#include "mimic/util/expected.h"

namespace mimic::hinges {

// The hinges of a solver, ends as float offsets (4 i for vertex i, like the sweep's springs).
struct HingeView {
  const uint32_t* ends = nullptr;  // 4 per hinge: e0, e1, a, b
  const float* k = nullptr;        // stiffness, g mm^2 / s^2 per rad^2
  const float* rest = nullptr;     // theta0
  const float* floor = nullptr;    // 2 per hinge: the floors of |nA|^2 and |nB|^2
  size_t count = 0;
};

// Each hinge's wings: for every edge (u, v) of `edges` (mesh vertices), the vertex a of the
// triangle that runs u -> v and b of the one that runs v -> u. Error naming the edge when it is
// not shared by exactly two triangles oriented that way (a boundary edge, a non-manifold one).
Expected<std::vector<std::array<uint32_t, 4>>> orientHinges(
    const TriMesh& mesh, const std::vector<std::array<uint32_t, 2>>& edges);

// Theta of one hinge from its four corners' positions (each 3 floats, x y z).
float dihedralAngle(const float* x0, const float* x1, const float* a, const float* b);
// |nA|^2 and |nB|^2 of one hinge, the quantities the floors apply to.
std::array<float, 2> wingAreas2(const float* x0, const float* x1, const float* a, const float* b);

// Adds k (theta - theta0) dtheta/dx of every hinge, minus its force, to g (4 floats per vertex,
// the sweep's accumulator of minus the force), from the positions x (4 floats per vertex).
void addMinusForces(const HingeView& h, const float* x, float* g);
// The sweep's pass (sweep::Sweep::pass): `data` is a HingeView.
void sweepPass(const void* data, const float* x, float* g);
double energy(const HingeView& h, const float* x);
// Per vertex, what the hinges add to a diagonal bound of the stiffness matrix at x, added to
// bound[i]: the Gauss-Newton part k g g^T (g = dtheta/dx; the rest of the Hessian, k (theta -
// theta0) d2theta/dx2, vanishes at rest) is at most k |g_i| sum_j |g_j| on vertex i's block, by
// Cauchy-Schwarz weighted by |g_j| ((g.y)^2 <= sum_j |g_j| sum_j (g_j.y_j)^2 / |g_j|).
void addRowSums(const HingeView& h, const float* x, std::vector<double>& bound);

}  // namespace mimic::hinges
