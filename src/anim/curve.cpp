#include "mimic/anim/curve.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <glm/geometric.hpp>

namespace mimic {

namespace {

using glm::dvec2;

// Blender's auto-handle constant: auto handles reach 1 / 2.5614 = 0.39 of the neighbouring
// interval in time.
constexpr double kAutoHandleScale = 2.5614;

// The time a single key's derived handles reach on each side (there is no neighbour to scale
// them by).
constexpr double kLoneKeyHandle = 1.0 / 3.0;

bool finite2(const dvec2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}

dvec2 point(const Key& k) {
  return {k.time, k.value};
}

bool isAuto(HandleType t) {
  return t == HandleType::Auto || t == HandleType::AutoClamped;
}

// The neighbours the handle rule sees: real keys, keys shifted by one period across the seam of
// a cyclic curve, or none at the ends of an open curve.
struct Neighbours {
  std::optional<dvec2> prev, next;
};

Neighbours neighbours(const Curve& c, size_t i) {
  const size_t n = c.keys.size();
  Neighbours nb;
  const bool cyclic = c.extrapolation == Extrapolation::Cyclic && n >= 2;
  const double period = n >= 2 ? c.keys[n - 1].time - c.keys[0].time : 0.0;
  if (i > 0)
    nb.prev = point(c.keys[i - 1]);
  else if (cyclic)  // the first and last keys stand for the same point of the cycle
    nb.prev = point(c.keys[n - 2]) - dvec2(period, 0.0);
  if (i + 1 < n)
    nb.next = point(c.keys[i + 1]);
  else if (cyclic)
    nb.next = point(c.keys[1]) + dvec2(period, 0.0);
  return nb;
}

// Auto-clamped: the handle may not pass the neighbour's value. Returns true when it had to be
// clamped.
bool clampToNeighbour(double keyValue, double neighbourValue, double* handleValue) {
  const double lo = std::min(keyValue, neighbourValue), hi = std::max(keyValue, neighbourValue);
  if (*handleValue < lo) {
    *handleValue = lo;
    return true;
  }
  if (*handleValue > hi) {
    *handleValue = hi;
    return true;
  }
  return false;
}

void computeDerived(Key& key, const Neighbours& nb, bool flattenEnds) {
  if (!isDerived(key.leftType) && !isDerived(key.rightType)) return;
  const dvec2 p2 = point(key);
  if (!nb.prev && !nb.next) {
    if (isDerived(key.leftType)) key.left = p2 - dvec2(kLoneKeyHandle, 0.0);
    if (isDerived(key.rightType)) key.right = p2 + dvec2(kLoneKeyHandle, 0.0);
    return;
  }
  // A missing neighbour is mirrored through the key, as Blender does.
  const dvec2 p1 = nb.prev ? *nb.prev : 2.0 * p2 - *nb.next;
  const dvec2 p3 = nb.next ? *nb.next : 2.0 * p2 - p1;
  const dvec2 dA = p2 - p1, dB = p3 - p2;
  double lenA = dA.x != 0.0 ? dA.x : 1.0;
  double lenB = dB.x != 0.0 ? dB.x : 1.0;

  if (isAuto(key.leftType) || isAuto(key.rightType)) {
    // The tangent's slope is the mean of the two secant slopes (tvec.x == 2).
    const dvec2 tvec = dB / lenB + dA / lenA;
    const double len = tvec.x * kAutoHandleScale;
    lenA = std::min(lenA, 5.0 * lenB);
    lenB = std::min(lenB, 5.0 * lenA);
    dvec2 left = p2 - tvec * (lenA / len);
    dvec2 right = p2 + tvec * (lenB / len);
    bool clamped = false;
    if (nb.prev && nb.next) {
      const double ydiff1 = nb.prev->y - p2.y, ydiff2 = nb.next->y - p2.y;
      const bool extreme = (ydiff1 <= 0.0 && ydiff2 <= 0.0) || (ydiff1 >= 0.0 && ydiff2 >= 0.0);
      if (key.leftType == HandleType::AutoClamped) {
        if (extreme)
          left.y = p2.y;
        else
          clamped |= clampToNeighbour(p2.y, nb.prev->y, &left.y);
      }
      if (key.rightType == HandleType::AutoClamped) {
        if (extreme)
          right.y = p2.y;
        else
          clamped |= clampToNeighbour(p2.y, nb.next->y, &right.y);
      }
    }
    if (clamped) {
      // Keep the key C1 with the shallower of the two slopes, so that neither side passes its
      // neighbour (Blender re-aligns from the left side only, which can overshoot on the right).
      const double sL = (p2.y - left.y) / (p2.x - left.x);
      const double sR = (right.y - p2.y) / (right.x - p2.x);
      const double s = std::abs(sL) <= std::abs(sR) ? sL : sR;
      left.y = p2.y - s * (p2.x - left.x);
      right.y = p2.y + s * (right.x - p2.x);
    }
    if (flattenEnds && isAuto(key.leftType) && isAuto(key.rightType)) left.y = right.y = p2.y;
    if (isAuto(key.leftType)) key.left = left;
    if (isAuto(key.rightType)) key.right = right;
  }
  if (key.leftType == HandleType::Vector) key.left = p2 - dA / 3.0;
  if (key.rightType == HandleType::Vector) key.right = p2 + dB / 3.0;
}

void alignKey(Key& key, std::optional<HandleSide> lead) {
  const dvec2 p2 = point(key);
  key.left.x = std::min(key.left.x, p2.x);
  key.right.x = std::max(key.right.x, p2.x);
  if (key.leftType == HandleType::Free || key.rightType == HandleType::Free) return;
  const bool alignLeft = key.leftType == HandleType::Aligned;
  const bool alignRight = key.rightType == HandleType::Aligned;
  if (!alignLeft && !alignRight) return;
  constexpr double eps = 1e-12;
  const auto follow = [&](dvec2& follower, const dvec2& leader) {
    const double lf = glm::length(follower - p2), ll = glm::length(leader - p2);
    if (ll <= eps) return;
    follower = p2 + (lf > 0.0 ? lf : ll) / ll * (p2 - leader);
  };
  // The user's handle leads; otherwise a non-aligned side leads, and of two aligned sides the
  // right one (Blender's order for an unselected key).
  HandleSide leader = HandleSide::Right;
  if (lead &&
      ((*lead == HandleSide::Left && alignRight) || (*lead == HandleSide::Right && alignLeft)))
    leader = *lead;
  else if (!alignLeft)
    leader = HandleSide::Left;
  if (leader == HandleSide::Right && alignLeft) follow(key.left, key.right);
  if (leader == HandleSide::Left && alignRight) follow(key.right, key.left);
}

double bernstein(double a, double b, double c, double d, double s) {
  const double u = 1.0 - s;
  return u * u * u * a + 3.0 * u * u * s * b + 3.0 * u * s * s * c + s * s * s * d;
}

double bernsteinDerivative(double a, double b, double c, double d, double s) {
  const double u = 1.0 - s;
  return 3.0 * (u * u * (b - a) + 2.0 * u * s * (c - b) + s * s * (d - c));
}

double evaluateSegment(const Curve& c, size_t k, double time) {
  const Key& a = c.keys[k];
  const Key& b = c.keys[k + 1];
  switch (a.interpolation) {
    case Interpolation::Constant:
      return a.value;
    case Interpolation::Linear: {
      const double f = (time - a.time) / (b.time - a.time);
      return a.value + f * (b.value - a.value);
    }
    case Interpolation::Bezier:
      break;
  }
  const BezierSegment seg = bezierSegment(c, k);
  const double s = solveBezierTime(seg.p0.x, seg.p1.x, seg.p2.x, seg.p3.x, time);
  return bernstein(seg.p0.y, seg.p1.y, seg.p2.y, seg.p3.y, s);
}

double slopeOf(const dvec2& from, const dvec2& to) {
  const double dx = to.x - from.x;
  return dx > 0.0 ? (to.y - from.y) / dx : 0.0;
}

double extrapolate(const Curve& c, double time) {
  const size_t n = c.keys.size();
  const bool before = time < c.keys[0].time;
  const Key& end = before ? c.keys[0] : c.keys[n - 1];
  if (c.extrapolation == Extrapolation::Constant) return end.value;
  // The end segment's mode decides the slope: the first segment's, or the last segment's.
  const Interpolation mode =
      before || n < 2 ? c.keys[0].interpolation : c.keys[n - 2].interpolation;
  double slope = 0.0;
  if (mode == Interpolation::Linear && n >= 2)
    slope = slopeOf(point(c.keys[0 + (before ? 0 : n - 2)]), point(c.keys[before ? 1 : n - 1]));
  else if (mode == Interpolation::Bezier)
    slope = before ? slopeOf(end.left, point(end)) : slopeOf(point(end), end.right);
  return end.value + slope * (time - end.time);
}

}  // namespace

const char* toString(Interpolation mode) {
  switch (mode) {
    case Interpolation::Constant:
      return "constant";
    case Interpolation::Linear:
      return "linear";
    case Interpolation::Bezier:
      return "bezier";
  }
  return "bezier";
}

const char* toString(HandleType type) {
  switch (type) {
    case HandleType::Free:
      return "free";
    case HandleType::Aligned:
      return "aligned";
    case HandleType::Vector:
      return "vector";
    case HandleType::Auto:
      return "auto";
    case HandleType::AutoClamped:
      return "auto-clamped";
  }
  return "auto-clamped";
}

const char* toString(Extrapolation mode) {
  switch (mode) {
    case Extrapolation::Constant:
      return "constant";
    case Extrapolation::Linear:
      return "linear";
    case Extrapolation::Cyclic:
      return "cyclic";
  }
  return "constant";
}

std::optional<Interpolation> interpolationFromString(const std::string& s) {
  for (Interpolation m : {Interpolation::Constant, Interpolation::Linear, Interpolation::Bezier})
    if (s == toString(m)) return m;
  return std::nullopt;
}

std::optional<HandleType> handleTypeFromString(const std::string& s) {
  for (HandleType t : {HandleType::Free, HandleType::Aligned, HandleType::Vector, HandleType::Auto,
                       HandleType::AutoClamped})
    if (s == toString(t)) return t;
  return std::nullopt;
}

std::optional<Extrapolation> extrapolationFromString(const std::string& s) {
  for (Extrapolation m : {Extrapolation::Constant, Extrapolation::Linear, Extrapolation::Cyclic})
    if (s == toString(m)) return m;
  return std::nullopt;
}

Status validateCurve(const Curve& c) {
  for (size_t i = 0; i < c.keys.size(); ++i) {
    const Key& k = c.keys[i];
    const std::string at = "key " + std::to_string(i) + ": ";
    if (!std::isfinite(k.time) || !std::isfinite(k.value))
      return Error{at + "time and value must be finite"};
    if (!finite2(k.left) || !finite2(k.right)) return Error{at + "handles must be finite"};
    if (k.left.x > k.time) return Error{at + "the left handle must not be later than the key"};
    if (k.right.x < k.time) return Error{at + "the right handle must not be earlier than the key"};
    if (i > 0 && !(c.keys[i - 1].time < k.time))
      return Error{at + "time must be later than the previous key's"};
  }
  return {};
}

void updateDerivedHandles(Curve& c) {
  const size_t n = c.keys.size();
  const bool flattenEnds = c.extrapolation == Extrapolation::Constant;
  for (size_t i = 0; i < n; ++i) {
    const bool end = i == 0 || i + 1 == n;
    computeDerived(c.keys[i], neighbours(c, i), flattenEnds && end);
  }
}

void recalculateHandles(Curve& c, std::optional<HandleLead> lead) {
  updateDerivedHandles(c);
  for (size_t i = 0; i < c.keys.size(); ++i) {
    std::optional<HandleSide> side;
    if (lead && lead->key == i) side = lead->side;
    alignKey(c.keys[i], side);
  }
}

double solveBezierTime(double x0, double x1, double x2, double x3, double time) {
  if (!(x3 > x0)) return 0.0;
  if (time <= x0) return 0.0;
  if (time >= x3) return 1.0;
  const double tol = 1e-14 * std::max(1.0, std::max(std::abs(x0), std::abs(x3)));
  double lo = 0.0, hi = 1.0;
  double s = (time - x0) / (x3 - x0);
  for (int it = 0; it < 100; ++it) {
    const double f = bernstein(x0, x1, x2, x3, s) - time;
    if (std::abs(f) <= tol) break;
    if (f < 0.0)
      lo = s;
    else
      hi = s;
    if (hi - lo <= 1e-16) break;
    const double d = bernsteinDerivative(x0, x1, x2, x3, s);
    double next = d > 0.0 ? s - f / d : -1.0;
    // Newton converges quadratically where it behaves; bisection guards the bracket.
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    s = next;
  }
  return s;
}

BezierSegment bezierSegment(const Curve& c, size_t k) {
  assert(k + 1 < c.keys.size());
  const Key& a = c.keys[k];
  const Key& b = c.keys[k + 1];
  BezierSegment seg{point(a), a.right, b.left, point(b)};
  seg.p1.x = std::max(seg.p1.x, seg.p0.x);
  seg.p2.x = std::min(seg.p2.x, seg.p3.x);
  // Blender's BKE_fcurve_correct_bezpart: handles reaching past each other in time are scaled
  // toward their keys by one factor, which keeps their slopes.
  const dvec2 h1 = seg.p0 - seg.p1, h2 = seg.p3 - seg.p2;
  const double len = seg.p3.x - seg.p0.x;
  const double len1 = std::abs(h1.x), len2 = std::abs(h2.x);
  if (len1 + len2 > len && len1 + len2 > 0.0) {
    const double fac = len / (len1 + len2);
    seg.p1 = seg.p0 - fac * h1;
    seg.p2 = seg.p3 - fac * h2;
  }
  return seg;
}

double evaluateCurve(const Curve& c, double time) {
  const size_t n = c.keys.size();
  if (n == 0) return 0.0;
  const double t0 = c.keys[0].time, tn = c.keys[n - 1].time;
  if (time < t0 || time > tn) {
    if (c.extrapolation != Extrapolation::Cyclic || n < 2) return extrapolate(c, time);
    const double period = tn - t0;
    double phase = std::fmod(time - t0, period);
    if (phase < 0.0) phase += period;
    time = t0 + phase;
    if (!(time < tn)) time = t0;  // rounding may land on the seam; the cycle restarts there
  }
  if (time >= tn) return c.keys[n - 1].value;
  // keys[k].time <= time < keys[k + 1].time
  const auto it = std::upper_bound(c.keys.begin(), c.keys.end(), time,
                                   [](double t, const Key& key) { return t < key.time; });
  const size_t k = size_t(it - c.keys.begin()) - 1;
  return evaluateSegment(c, k, time);
}

}  // namespace mimic
