#pragma once
// Curve: one animation graph of the paper (section 4 end, 5.3), the variation in time of a
// force amplitude, of the face's age or of a wrinkle's emphasis, as Blender's F-curves define it.
//
// Contract. A Curve is plain data: keys sorted by strictly increasing time (seconds), each
// with a value (unitless amplitude, years for age, an emphasis factor) and two handles, left
// and right, that are absolute (time, value) points. A key's `interpolation` governs the
// segment from that key to the next one:
//   constant  the key's value until the next key;
//   linear    straight line to the next key;
//   bezier    the cubic Bezier (key, key.right, next.left, next) in the (time, value) plane.
// Handle types (per side, as Blender's): free and aligned are positions the user sets (aligned
// keeps the two handles of a key collinear, so the curve is C1 there); vector points at the
// neighbouring key at 1/3 of the way; auto gives a Catmull-Rom-like tangent (the mean of the
// two neighbouring secant slopes); auto-clamped is auto made flat at local extremes and at
// the ends of a constant-extrapolated curve, and never overshoots the neighbouring keys'
// values. Outside the keys, `extrapolation` holds the end value (constant), continues the end
// slope (linear: the end handle's direction for a bezier end segment, the end segment's line
// for a linear one, flat for a constant one) or repeats the keyed range (cyclic; its period
// is last time - first time).
//
// A Bezier segment is a function of time because its handles are clamped in time exactly as
// Blender does: each handle stays on its side of its key, and when the two handles of a
// segment reach further in time than the segment is long, both are scaled toward their keys
// by the same factor (which keeps their slopes). The time cubic is then monotone and is
// inverted by safeguarded Newton iteration.
//
// The derived handles (auto, auto-clamped, vector) are functions of the keys alone:
// updateDerivedHandles() recomputes them and touches nothing else, so loading a curve and
// recomputing changes no stored bit. recalculateHandles() also re-aligns aligned handles and
// clamps handle times; editing operations (curve_edit.h) call it.
//
// evaluateCurve() allocates nothing and is O(log keys). Precondition for all functions here:
// validateCurve() is ok (asserted in debug builds where cheap).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "mimic/util/expected.h"

namespace mimic {

enum class Interpolation { Constant, Linear, Bezier };
enum class HandleType { Free, Aligned, Vector, Auto, AutoClamped };
enum class Extrapolation { Constant, Linear, Cyclic };
enum class HandleSide { Left, Right };

const char* toString(Interpolation mode);
const char* toString(HandleType type);
const char* toString(Extrapolation mode);
std::optional<Interpolation> interpolationFromString(const std::string& s);
std::optional<HandleType> handleTypeFromString(const std::string& s);
std::optional<Extrapolation> extrapolationFromString(const std::string& s);

struct Key {
  double time = 0.0;  // seconds
  double value = 0.0;
  Interpolation interpolation = Interpolation::Bezier;  // of the segment to the next key
  HandleType leftType = HandleType::AutoClamped;
  HandleType rightType = HandleType::AutoClamped;
  glm::dvec2 left{0.0};   // (time, value); time <= this key's time
  glm::dvec2 right{0.0};  // (time, value); time >= this key's time

  HandleType& type(HandleSide side) { return side == HandleSide::Left ? leftType : rightType; }
  HandleType type(HandleSide side) const { return side == HandleSide::Left ? leftType : rightType; }
  glm::dvec2& handle(HandleSide side) { return side == HandleSide::Left ? left : right; }
  const glm::dvec2& handle(HandleSide side) const {
    return side == HandleSide::Left ? left : right;
  }
  bool operator==(const Key&) const = default;
};

struct Curve {
  std::vector<Key> keys;  // strictly increasing time
  Extrapolation extrapolation = Extrapolation::Constant;
  bool operator==(const Curve&) const = default;
};

// True when the side's position is computed from the keys rather than stored.
inline bool isDerived(HandleType t) {
  return t == HandleType::Vector || t == HandleType::Auto || t == HandleType::AutoClamped;
}

// Finite times, values and handles; strictly increasing key times; each handle on its side
// of its key. The message names the key ("key 3: ...").
Status validateCurve(const Curve& curve);

// Recomputes the auto, auto-clamped and vector sides from the key positions only.
void updateDerivedHandles(Curve& curve);

// updateDerivedHandles, then clamps every handle to its side of its key and aligns aligned
// handles to the other side of their key (when both sides are aligned, the right one leads,
// as in Blender). `lead`, when given, names a (key, side) whose handle was just moved by the
// user: its partner follows it instead.
struct HandleLead {
  size_t key = 0;
  HandleSide side = HandleSide::Right;
};
void recalculateHandles(Curve& curve, std::optional<HandleLead> lead = std::nullopt);

// The curve's value at `time` (any finite time). An empty curve evaluates to 0.
double evaluateCurve(const Curve& curve, double time);

// The parameter s in [0, 1] where the time cubic x(s) = B(x0, x1, x2, x3) reaches `time`, for
// control times x0 <= x1 <= x2 <= x3 (monotone) and x0 <= time <= x3. Exposed for tests.
double solveBezierTime(double x0, double x1, double x2, double x3, double time);

// The Bezier segment from key k to key k+1 with its handles clamped in time as evaluation
// uses them (control points p0, p1, p2, p3). Exposed for tests and for drawing the curve.
struct BezierSegment {
  glm::dvec2 p0, p1, p2, p3;
};
BezierSegment bezierSegment(const Curve& curve, size_t k);

}  // namespace mimic
