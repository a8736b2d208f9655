#include "mimic/bulge/arc_length_table.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

namespace mimic {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Number of steps in [lo, hi], or -1 when it is not a whole number (to 1e-9 relative).
long wholeSteps(double lo, double hi, double step) {
  const double steps = (hi - lo) / step;
  const double n = std::round(steps);
  if (!(n >= 1.0) || n > 1e9 || std::abs(steps - n) > 1e-9 * std::max(1.0, n)) return -1;
  return long(n);
}

bool failWith(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// Clamped cell coordinate: index of the cell's lower node and the fraction inside it.
struct Cell {
  int index;
  double t;
};

inline Cell cellOf(double f, int count) {
  f = std::clamp(f, 0.0, double(count - 1));
  const int i = std::min(int(f), count - 2);
  return {i, f - i};
}

}  // namespace

bool ArcLengthTable::Options::validate(std::string* error) const {
  const std::pair<const char*, double> finite[] = {
      {"dMin", dMin},           {"dMax", dMax},
      {"dStep", dStep},         {"aMax", aMax},
      {"aStep", aStep},         {"alphaMax", alphaMax},
      {"alphaStep", alphaStep}, {"quadratureTolerance", quadratureTolerance}};
  for (const auto& [name, v] : finite)
    if (!std::isfinite(v))
      return failWith(error, std::string("table option ") + name + " is not finite");
  if (dMin <= 0.0) return failWith(error, "table option dMin must be > 0");
  if (dStep <= 0.0 || aStep <= 0.0 || alphaStep <= 0.0)
    return failWith(error, "table options dStep, aStep, alphaStep must be > 0");
  if (dMax <= dMin) return failWith(error, "table option dMax must be > dMin");
  if (aMax <= 0.0) return failWith(error, "table option aMax must be > 0");
  if (alphaMax <= 0.0 || alphaMax > std::numbers::pi * (1.0 + 1e-12))
    return failWith(error, "table option alphaMax must be in (0, pi]");
  if (wholeSteps(dMin, dMax, dStep) < 0)
    return failWith(error, "table option dMax - dMin must be a whole number of dStep");
  if (wholeSteps(0.0, aMax, aStep) < 0)
    return failWith(error, "table option aMax must be a whole number of aStep");
  if (wholeSteps(0.0, alphaMax, alphaStep) < 0)
    return failWith(error, "table option alphaMax must be a whole number of alphaStep");
  if (!(quadratureTolerance > 0.0 && quadratureTolerance < 1e-3))
    return failWith(error, "table option quadratureTolerance must be in (0, 1e-3)");
  std::string asymmetryError;
  if (!asymmetry.validate(&asymmetryError)) return failWith(error, "table " + asymmetryError);
  if (asymmetry.angleRatio * alphaMax > std::numbers::pi * (1.0 + 1e-12))
    return failWith(error, "table option asymmetry.angleRatio * alphaMax must be <= pi");
  const double nodes = double(wholeSteps(dMin, dMax, dStep) + 1) *
                       double(wholeSteps(0.0, aMax, aStep) + 1) *
                       double(wholeSteps(0.0, alphaMax, alphaStep) + 1);
  if (nodes > double(maxNodes))
    return failWith(error, "table grid has " + std::to_string(size_t(nodes)) +
                               " nodes, more than maxNodes = " + std::to_string(maxNodes));
  return true;
}

Expected<ArcLengthTable> ArcLengthTable::build(const Options& options) {
  std::string error;
  if (!options.validate(&error)) return Error{error};
  ArcLengthTable t;
  t.options_ = options;
  t.options_.alphaMax = std::min(options.alphaMax, std::numbers::pi);
  t.nd_ = int(wholeSteps(options.dMin, options.dMax, options.dStep)) + 1;
  t.na_ = int(wholeSteps(0.0, options.aMax, options.aStep)) + 1;
  t.nalpha_ = int(wholeSteps(0.0, t.options_.alphaMax, options.alphaStep)) + 1;
  t.strideA_ = size_t(t.nalpha_);
  t.strideD_ = size_t(t.na_) * t.strideA_;
  t.invDStep_ = 1.0 / options.dStep;
  t.invAStep_ = 1.0 / options.aStep;
  t.invAlphaStep_ = 1.0 / options.alphaStep;
  t.values_.resize(size_t(t.nd_) * t.strideD_);

  const auto start = std::chrono::steady_clock::now();
  AdaptiveArcLengthOptions quadrature;
  quadrature.relativeTolerance = options.quadratureTolerance;
  int intervals = 0;
  for (int i = 0; i < t.nd_; ++i)
    for (int j = 0; j < t.na_; ++j)
      for (int k = 0; k < t.nalpha_; ++k) {
        const BulgeSegment s{t.dAt(i), t.aAt(j), std::min(t.alphaAt(k), t.options_.alphaMax),
                             options.asymmetry};
        const ArcLengthSummary sum = bulgeArcLengthAdaptive(s, quadrature);
        intervals += sum.intervals;
        t.values_[size_t(i) * t.strideD_ + size_t(j) * t.strideA_ + size_t(k)] = float(sum.length);
      }
  t.summary_.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  t.summary_.nodes = t.values_.size();
  t.summary_.bytes = t.values_.size() * sizeof(float);
  t.summary_.quadratureIntervals = intervals;
  return t;
}

double ArcLengthTable::lookup(double d, double a, double alpha) const {
  if (!std::isfinite(d) || !std::isfinite(a) || !std::isfinite(alpha)) return kNaN;
  const Cell ci = cellOf((d - options_.dMin) * invDStep_, nd_);
  const Cell cj = cellOf(a * invAStep_, na_);
  const Cell ck = cellOf(alpha * invAlphaStep_, nalpha_);
  const float* p =
      values_.data() + size_t(ci.index) * strideD_ + size_t(cj.index) * strideA_ + size_t(ck.index);
  const float* q = p + strideD_;
  // Interpolate along α, then a, then d: eq. 14 factored into seven lerps.
  const double tk = ck.t;
  const double s00 = p[0] + tk * (p[1] - p[0]);
  const double s01 = p[strideA_] + tk * (p[strideA_ + 1] - p[strideA_]);
  const double s10 = q[0] + tk * (q[1] - q[0]);
  const double s11 = q[strideA_] + tk * (q[strideA_ + 1] - q[strideA_]);
  const double s0 = s00 + cj.t * (s01 - s00);
  const double s1 = s10 + cj.t * (s11 - s10);
  return s0 + ci.t * (s1 - s0);
}

ArcLengthTable::ScaledLookup ArcLengthTable::lookupScaled(double d, double a, double alpha) const {
  ScaledLookup r;
  if (!std::isfinite(d) || !std::isfinite(a) || !std::isfinite(alpha) || d <= 0.0 || a < 0.0) {
    r.length = kNaN;
    return r;
  }
  if (alpha < 0.0 || alpha > options_.alphaMax) {
    r.clamped = true;
    alpha = std::clamp(alpha, 0.0, options_.alphaMax);
  }
  // Any k in [kLo, kHi] maps (d, a) into the box; 1 when possible, else the nearest bound.
  const double kLo = std::max(d / options_.dMax, a / options_.aMax);
  const double kHi = d / options_.dMin;
  if (kLo <= kHi) {
    r.scale = std::clamp(1.0, kLo, kHi);
  } else {
    r.scale = kHi;
    a = options_.aMax * kHi;
    r.clamped = true;
  }
  r.length = r.scale * lookup(d / r.scale, a / r.scale, alpha);
  return r;
}

ArcLengthTable::AlphaSlice ArcLengthTable::alphaSlice(double d, double a) const {
  assert(std::isfinite(d) && std::isfinite(a));
  const Cell ci = cellOf((d - options_.dMin) * invDStep_, nd_);
  const Cell cj = cellOf(a * invAStep_, na_);
  AlphaSlice s;
  s.p00 = values_.data() + size_t(ci.index) * strideD_ + size_t(cj.index) * strideA_;
  s.p01 = s.p00 + strideA_;
  s.p10 = s.p00 + strideD_;
  s.p11 = s.p10 + strideA_;
  s.w00 = (1.0 - ci.t) * (1.0 - cj.t);
  s.w01 = (1.0 - ci.t) * cj.t;
  s.w10 = ci.t * (1.0 - cj.t);
  s.w11 = ci.t * cj.t;
  s.alphaStep = options_.alphaStep;
  s.alphaCount = nalpha_;
  return s;
}

double ArcLengthTable::AlphaSlice::at(double alpha) const {
  const Cell ck = cellOf(alpha / alphaStep, alphaCount);
  const double s0 = atNode(ck.index), s1 = atNode(ck.index + 1);
  return s0 + ck.t * (s1 - s0);
}

float ArcLengthTable::node(int i, int j, int k) const {
  assert(i >= 0 && i < nd_ && j >= 0 && j < na_ && k >= 0 && k < nalpha_);
  return values_[size_t(i) * strideD_ + size_t(j) * strideA_ + size_t(k)];
}

}  // namespace mimic
