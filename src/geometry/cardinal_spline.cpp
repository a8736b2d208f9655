#include "mimic/geometry/cardinal_spline.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <glm/geometric.hpp>

namespace mimic {

CardinalBasis cardinalBasis(double t, double s) {
  // Rows of Clark's Cardinal matrix applied to [t^3 t^2 t 1]; weights of P0..P3.
  const double t2 = t * t, t3 = t2 * t;
  CardinalBasis b;
  b.w = {-s * t3 + 2 * s * t2 - s * t,             //
         (2 - s) * t3 + (s - 3) * t2 + 1,          //
         (s - 2) * t3 + (3 - 2 * s) * t2 + s * t,  //
         s * t3 - s * t2};
  b.dw = {-3 * s * t2 + 4 * s * t - s,                 //
          3 * (2 - s) * t2 + 2 * (s - 3) * t,          //
          3 * (s - 2) * t2 + 2 * (3 - 2 * s) * t + s,  //
          3 * s * t2 - 2 * s * t};
  return b;
}

CardinalSurface::CardinalSurface(const ControlGrid* grid, double tension)
    : grid_(grid), tension_(tension) {
  assert(grid_ && grid_->nu >= 4 && grid_->nv >= 4);
  assert(grid_->points.size() == size_t(grid_->nu) * size_t(grid_->nv));
  assert(tension_ > 0.0);
}

namespace {

// Splits a global parameter into (patch, local) so that the last knot belongs to the last patch.
void split(double x, int patches, int* patch, double* local) {
  x = std::clamp(x, 0.0, double(patches));
  int p = std::min(int(std::floor(x)), patches - 1);
  *patch = p;
  *local = x - p;
}

}  // namespace

SurfacePoint CardinalSurface::evaluatePatch(int pu, int pv, double s, double t) const {
  assert(pu >= 0 && pu < grid_->patchesU() && pv >= 0 && pv < grid_->patchesV());
  const CardinalBasis bu = cardinalBasis(s, tension_);
  const CardinalBasis bv = cardinalBasis(t, tension_);
  SurfacePoint sp;
  sp.position = glm::dvec3(0.0);
  for (int b = 0; b < 4; ++b) {
    glm::dvec3 row(0.0), rowDu(0.0);
    for (int a = 0; a < 4; ++a) {
      const glm::dvec3& p = grid_->at(pu + a, pv + b);
      row += bu.w[a] * p;
      rowDu += bu.dw[a] * p;
    }
    sp.position += bv.w[b] * row;
    sp.du += bv.w[b] * rowDu;
    sp.dv += bv.dw[b] * row;
  }
  const glm::dvec3 n = glm::cross(sp.du, sp.dv);
  const double len = glm::length(n);
  sp.normal = len > 0.0 ? n / len : glm::dvec3(0.0, 0.0, 1.0);
  return sp;
}

SurfacePoint CardinalSurface::evaluate(double u, double v) const {
  int pu, pv;
  double s, t;
  split(u, grid_->patchesU(), &pu, &s);
  split(v, grid_->patchesV(), &pv, &t);
  return evaluatePatch(pu, pv, s, t);
}

std::vector<glm::dvec3> CardinalSurface::isoline(IsoAxis axis, double value, double from, double to,
                                                 int samples) const {
  assert(samples >= 2);
  std::vector<glm::dvec3> out;
  out.reserve(size_t(samples));
  for (int k = 0; k < samples; ++k) {
    const double x = from + (to - from) * double(k) / double(samples - 1);
    out.push_back(axis == IsoAxis::U ? position(value, x) : position(x, value));
  }
  return out;
}

}  // namespace mimic
