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
// A triangle that collapses would make 1 / |nA| unbounded, and its angle means nothing: each
// wing weighs the energy by s(t) = t^2 (3 - 2t), t = |n|^2 / fade clamped to [0, 1], with the
// fade kFadeFraction of the rest |n|^2:
//   E = 1/2 k sA sB (theta - theta0)^2,
// whose whole gradient is the force, so a hinge stays conservative as a wing collapses, its
// force goes to zero with the wing, and its stiffness k s |dtheta/dx|^2 stays within
// 1.125 / kFadeFraction of the rest value (s / t peaks at 9/8). Both matter: a floor on |n|^2
// (no gradient, up to 100x stiffer) and a fade at 1/16 (up to 18x) left the lips moving under
// the tightener at 2 on coarse faces; a fade at 1/5 or more weakens the hinges of a lip that
// rolls in on the way back from a pose enough to let it fold over (docs/muscles.md). At rest
// every wing is above its fade, so E, its gradient and the step's bound are the unweighted
// ones there.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mimic/geometry/mesh.h"
#include "mimic/util/expected.h"

namespace mimic::hinges {

// A wing's fade, as a fraction of its rest |n|^2 (see above): its area at 32 % of rest.
inline constexpr float kFadeFraction = 0.1f;

// The hinges of a solver, ends as float offsets (4 i for vertex i, like the sweep's springs).
struct HingeView {
  const uint32_t* ends = nullptr;  // 4 per hinge: e0, e1, a, b
  const float* k = nullptr;        // stiffness, g mm^2 / s^2 per rad^2
  const float* rest = nullptr;     // theta0
  const float* fade = nullptr;     // 2 per hinge: the fades of |nA|^2 and |nB|^2
  size_t count = 0;
};

// Each hinge's wings: for every edge (u, v) of `edges` (mesh vertices), the vertex a of the
// triangle that runs u -> v and b of the one that runs v -> u. Error naming the edge when it is
// not shared by exactly two triangles oriented that way (a boundary edge, a non-manifold one).
Expected<std::vector<std::array<uint32_t, 4>>> orientHinges(
    const TriMesh& mesh, const std::vector<std::array<uint32_t, 2>>& edges);

// Theta of one hinge from its four corners' positions (each 3 floats, x y z).
float dihedralAngle(const float* x0, const float* x1, const float* a, const float* b);
// |nA|^2 and |nB|^2 of one hinge, the quantities the fades apply to.
std::array<float, 2> wingAreas2(const float* x0, const float* x1, const float* a, const float* b);

// Adds dE/dx of every hinge, minus its force, to g (4 floats per vertex,
// the sweep's accumulator of minus the force), from the positions x (4 floats per vertex).
void addMinusForces(const HingeView& h, const float* x, float* g);
// The sweep's pass (sweep::Sweep::pass): `data` is a HingeView.
void sweepPass(const void* data, const float* x, float* g);
double energy(const HingeView& h, const float* x);
// Per vertex, what the hinges add to a diagonal bound of the stiffness matrix at x, added to
// bound[i]: the Gauss-Newton part k sA sB g g^T (g = dtheta/dx; the rest of the Hessian, the
// terms in theta - theta0, vanishes at rest) is at most k |g_i| sum_j |g_j| on vertex i's block, by
// Cauchy-Schwarz weighted by |g_j| ((g.y)^2 <= sum_j |g_j| sum_j (g_j.y_j)^2 / |g_j|).
void addRowSums(const HingeView& h, const float* x, std::vector<double>& bound);

}  // namespace mimic::hinges
