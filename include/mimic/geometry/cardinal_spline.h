#pragma once
// Tensor-product Cardinal spline surfaces (Clark 1981), the representation of the wrinkle mask.
//
// A ControlGrid holds nu x nv control points P(i, j), i along u (toward the subject's left, +X),
// j along v (upward, +Y). Each patch uses a 4x4 block of points; patch (pu, pv) spans
// u in [pu, pu + 1], v in [pv, pv + 1], so the whole surface is parameterised over
// u in [0, nu - 3], v in [0, nv - 3]. At integer parameters (a, b) the surface passes through
// the interior control point P(a + 1, b + 1); the outer ring of control points only shapes the
// boundary tangents. The integer lines u = a and v = b are the patches' 0-isolines, the lines
// the wrinkle mask aligns with wrinkles.
//
// The Cardinal tangent at P_i is s * (P_{i+1} - P_{i-1}) with s the tension parameter:
// s = 0.5 is Catmull-Rom. The surface is C1 for any s and interpolates interior points.
// Normals are du x dv normalised, which points outward (+Z) for the mask's convention.

#include <array>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace mimic {

struct ControlGrid {
  int nu = 0;
  int nv = 0;
  std::vector<glm::dvec3> points;  // row-major: index i + nu * j

  ControlGrid() = default;
  ControlGrid(int nu_, int nv_) : nu(nu_), nv(nv_), points(size_t(nu_) * size_t(nv_)) {}

  glm::dvec3& at(int i, int j) { return points[size_t(i) + size_t(nu) * size_t(j)]; }
  const glm::dvec3& at(int i, int j) const { return points[size_t(i) + size_t(nu) * size_t(j)]; }
  int patchesU() const { return nu - 3; }
  int patchesV() const { return nv - 3; }
};

struct SurfacePoint {
  glm::dvec3 position{0.0};
  glm::dvec3 du{0.0};  // dP/du
  glm::dvec3 dv{0.0};  // dP/dv
  glm::dvec3 normal{0.0, 0.0, 1.0};
};

// Cardinal basis weights and their derivatives at t in [0, 1] for tension s.
struct CardinalBasis {
  std::array<double, 4> w;
  std::array<double, 4> dw;
};
CardinalBasis cardinalBasis(double t, double tension);

enum class IsoAxis {
  U,  // a u = const isoline: the curve v -> S(u0, v)
  V,  // a v = const isoline: the curve u -> S(u, v0)
};

class CardinalSurface {
 public:
  // Precondition: grid.nu >= 4, grid.nv >= 4, tension > 0.
  explicit CardinalSurface(const ControlGrid* grid, double tension = 0.5);

  double tension() const { return tension_; }
  double uMax() const { return grid_->nu - 3; }
  double vMax() const { return grid_->nv - 3; }

  // Evaluates at global (u, v), clamped to the parameter domain.
  SurfacePoint evaluate(double u, double v) const;
  glm::dvec3 position(double u, double v) const { return evaluate(u, v).position; }
  // Evaluates patch (pu, pv) at local (s, t) in [0, 1]^2, without clamping to a neighbour.
  SurfacePoint evaluatePatch(int pu, int pv, double s, double t) const;

  // The isoline at `value` of `axis`, sampled at `samples` evenly spaced parameters over
  // [from, to] of the other parameter (samples >= 2).
  std::vector<glm::dvec3> isoline(IsoAxis axis, double value, double from, double to,
                                  int samples) const;

 private:
  const ControlGrid* grid_;
  double tension_;
};

}  // namespace mimic
