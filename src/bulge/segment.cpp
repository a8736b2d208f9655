#include "mimic/bulge/segment.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace mimic {
namespace {

// Positive Gauss–Legendre nodes on [−1, 1] and their weights (Newton on P_n in long double).
constexpr std::array<double, 8> kX16 = {
    0.98940093499164993, 0.94457502307323258, 0.86563120238783174, 0.75540440835500303,
    0.61787624440264375, 0.45801677765722739, 0.28160355077925891, 0.09501250983763744};
constexpr std::array<double, 8> kW16 = {
    0.027152459411754095, 0.062253523938647893, 0.095158511682492785, 0.12462897125553387,
    0.14959598881657673,  0.16915651939500254,  0.18260341504492359,  0.1894506104550685};
constexpr std::array<double, 4> kX8 = {0.96028985649753623, 0.79666647741362674,
                                       0.52553240991632899, 0.1834346424956498};
constexpr std::array<double, 4> kW8 = {0.10122853629037626, 0.22238103445337447,
                                       0.31370664587788729, 0.36268378337836198};

// C'(u) = c0 + c1 u + c2 u², from the Hermite basis derivatives with P0 = 0, P1 = (d, 0):
// C'(u) = 6u(1 − u)·P1 + (3u² − 4u + 1)·T0 + (3u² − 2u)·T1.
struct DerivativePoly {
  double x0, x1, x2, y0, y1, y2;

  double speed(double u) const {
    const double x = x0 + u * (x1 + u * x2);
    const double y = y0 + u * (y1 + u * y2);
    return std::sqrt(x * x + y * y);
  }
};

// One sin/cos pair for a symmetric segment (its end tangent mirrors the start one).
DerivativePoly derivativePoly(const BulgeSegment& s) {
  const double c = std::cos(s.alpha), sn = std::sin(s.alpha);
  const double t0x = s.a * c, t0y = s.a * sn;
  double t1x = t0x, t1y = -t0y;
  if (!s.asymmetry.isSymmetric()) {
    const double a1 = s.asymmetry.amplitudeRatio * s.a;
    const double alpha1 = s.asymmetry.angleRatio * s.alpha;
    t1x = a1 * std::cos(alpha1);
    t1y = -a1 * std::sin(alpha1);
  }
  return {t0x,
          6.0 * s.d - 4.0 * t0x - 2.0 * t1x,
          -6.0 * s.d + 3.0 * t0x + 3.0 * t1x,
          t0y,
          -4.0 * t0y - 2.0 * t1y,
          3.0 * t0y + 3.0 * t1y};
}

// The 16-point rule mapped once onto [0, 1/2] and [0, 1], so the hot loop is 16 Horner pairs
// and square roots over constant arrays.
struct MappedRule {
  std::array<double, 16> u, w;
};

constexpr MappedRule mapRule(double lo, double hi) {
  MappedRule r{};
  const double m = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  for (size_t i = 0; i < kX16.size(); ++i) {
    r.u[2 * i] = m - h * kX16[i];
    r.u[2 * i + 1] = m + h * kX16[i];
    r.w[2 * i] = r.w[2 * i + 1] = h * kW16[i];
  }
  return r;
}

constexpr MappedRule kHalfRule = mapRule(0.0, 0.5);
constexpr MappedRule kUnitRule = mapRule(0.0, 1.0);

// Σ w[i]·|C'(u[i])| for an even n. Square-root throughput bounds this loop and std::sqrt's
// errno contract keeps GCC from pairing the roots, so on x86-64 (SSE2 is baseline) two lanes
// go through one sqrtpd.
double weightedSpeedSum(const DerivativePoly& p, const double* u, const double* w, size_t n) {
#if defined(__SSE2__)
  __m128d sum = _mm_setzero_pd();
  const __m128d x0 = _mm_set1_pd(p.x0), x1 = _mm_set1_pd(p.x1), x2 = _mm_set1_pd(p.x2);
  const __m128d y0 = _mm_set1_pd(p.y0), y1 = _mm_set1_pd(p.y1), y2 = _mm_set1_pd(p.y2);
  for (size_t i = 0; i < n; i += 2) {
    const __m128d t = _mm_loadu_pd(u + i);
    const __m128d x = _mm_add_pd(x0, _mm_mul_pd(t, _mm_add_pd(x1, _mm_mul_pd(t, x2))));
    const __m128d y = _mm_add_pd(y0, _mm_mul_pd(t, _mm_add_pd(y1, _mm_mul_pd(t, y2))));
    const __m128d speed = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(x, x), _mm_mul_pd(y, y)));
    sum = _mm_add_pd(sum, _mm_mul_pd(_mm_loadu_pd(w + i), speed));
  }
  alignas(16) double lanes[2];
  _mm_store_pd(lanes, sum);
  return lanes[0] + lanes[1];
#else
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) sum += w[i] * p.speed(u[i]);
  return sum;
#endif
}

double applyRule(const DerivativePoly& p, const MappedRule& r) {
  return weightedSpeedSum(p, r.u.data(), r.w.data(), r.u.size());
}

double gauss8(const DerivativePoly& p, double lo, double hi) {
  const double m = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  std::array<double, 8> u, w;
  for (size_t i = 0; i < kX8.size(); ++i) {
    u[2 * i] = m - h * kX8[i];
    u[2 * i + 1] = m + h * kX8[i];
    w[2 * i] = w[2 * i + 1] = kW8[i];
  }
  return h * weightedSpeedSum(p, u.data(), w.data(), u.size());
}

// Up to six cut points in [0, 1]: the ends and the roots of both derivative components.
struct Cuts {
  std::array<double, 6> u{};
  int count = 0;
  void push(double v) {
    // Insertion keeps them sorted (std::sort on this tiny array trips GCC 12's -Warray-bounds).
    int i = count++;
    for (; i > 0 && u[i - 1] > v; --i) u[i] = u[i - 1];
    u[i] = v;
  }
};

// Roots of c0 + c1 u + c2 u² strictly inside (0, 1), appended to `out`.
void appendUnitRoots(double c0, double c1, double c2, Cuts& out) {
  const double scale = std::abs(c0) + std::abs(c1) + std::abs(c2);
  if (scale == 0.0) return;
  auto keep = [&](double u) {
    if (u > 0.0 && u < 1.0) out.push(u);
  };
  if (std::abs(c2) <= 1e-14 * scale) {
    if (std::abs(c1) > 1e-14 * scale) keep(-c0 / c1);
    return;
  }
  const double disc = c1 * c1 - 4.0 * c2 * c0;
  if (disc < 0.0) return;
  // Stable form: q = −(c1 + sign(c1)·√disc)/2, roots q/c2 and c0/q.
  const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
  keep(q / c2);
  if (q != 0.0) keep(c0 / q);
}

struct AdaptiveState {
  const DerivativePoly& poly;
  int maxDepth;
  int maxIntervals;
  double errorSum = 0.0;
  int intervals = 0;
  bool converged = true;
};

double adaptive(AdaptiveState& st, double lo, double hi, double whole, double tol, int depth) {
  const double mid = 0.5 * (lo + hi);
  const double left = gauss8(st.poly, lo, mid);
  const double right = gauss8(st.poly, mid, hi);
  const double diff = std::abs(left + right - whole);
  // The interval budget keeps an unreachable tolerance (rounding) from recursing 2^maxDepth
  // times.
  if (diff <= tol || depth >= st.maxDepth || st.intervals >= st.maxIntervals || mid <= lo ||
      mid >= hi) {
    if (diff > tol) st.converged = false;
    st.errorSum += diff;
    ++st.intervals;
    return left + right;
  }
  return adaptive(st, lo, mid, left, 0.5 * tol, depth + 1) +
         adaptive(st, mid, hi, right, 0.5 * tol, depth + 1);
}

// S is homogeneous, so quadrature runs on the segment scaled to max(d, a) = 1: squares of
// |C'| can then neither overflow nor underflow, whatever the unit.
double normalise(const BulgeSegment& s, BulgeSegment& unit) {
  const double m = std::max(s.d, s.a);
  unit = {s.d / m, s.a / m, s.alpha, s.asymmetry};
  return m;
}

}  // namespace

bool BulgeAsymmetry::validate(std::string* error) const {
  auto bad = [&](const char* name, double v) {
    if (std::isfinite(v) && v > 0.0) return false;
    if (error)
      *error =
          std::string("asymmetry.") + name + " must be finite and > 0, got " + std::to_string(v);
    return true;
  };
  return !bad("amplitudeRatio", amplitudeRatio) && !bad("angleRatio", angleRatio);
}

bool BulgeSegment::validate(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!std::isfinite(d) || d <= 0.0)
    return fail("d must be finite and > 0, got " + std::to_string(d));
  if (!std::isfinite(a) || a < 0.0)
    return fail("a must be finite and >= 0, got " + std::to_string(a));
  if (!std::isfinite(alpha) || alpha < 0.0 || alpha > std::numbers::pi)
    return fail("alpha must be in [0, pi], got " + std::to_string(alpha));
  return asymmetry.validate(error);
}

glm::dvec2 bulgeStartTangent(const BulgeSegment& s) {
  return {s.a * std::cos(s.alpha), s.a * std::sin(s.alpha)};
}

glm::dvec2 bulgeEndTangent(const BulgeSegment& s) {
  if (s.asymmetry.isSymmetric()) return {s.a * std::cos(s.alpha), -s.a * std::sin(s.alpha)};
  const double a1 = s.asymmetry.amplitudeRatio * s.a;
  const double alpha1 = s.asymmetry.angleRatio * s.alpha;
  return {a1 * std::cos(alpha1), -a1 * std::sin(alpha1)};
}

glm::dvec2 bulgePoint(const BulgeSegment& s, double u) {
  const double u2 = u * u, u3 = u2 * u;
  const double h10 = u3 - 2.0 * u2 + u;
  const double h01 = -2.0 * u3 + 3.0 * u2;
  const double h11 = u3 - u2;
  return h01 * glm::dvec2(s.d, 0.0) + h10 * bulgeStartTangent(s) + h11 * bulgeEndTangent(s);
}

glm::dvec2 bulgeDerivative(const BulgeSegment& s, double u) {
  const DerivativePoly p = derivativePoly(s);
  return {p.x0 + u * (p.x1 + u * p.x2), p.y0 + u * (p.y1 + u * p.y2)};
}

double bulgeArcLengthGauss16(const BulgeSegment& s) {
  assert(s.validate(nullptr));
  BulgeSegment unit;
  const double m = normalise(s, unit);
  const DerivativePoly p = derivativePoly(unit);
  if (s.asymmetry.isSymmetric()) return 2.0 * m * applyRule(p, kHalfRule);
  return m * applyRule(p, kUnitRule);
}

bool AdaptiveArcLengthOptions::validate(std::string* error) const {
  auto failWith = [&](const char* message) {
    if (error) *error = message;
    return false;
  };
  if (!(relativeTolerance >= 1e-15 && relativeTolerance < 1.0))
    return failWith("relativeTolerance must be in [1e-15, 1)");
  if (maxDepth < 1 || maxDepth > 60) return failWith("maxDepth must be in [1, 60]");
  if (maxIntervals < 1) return failWith("maxIntervals must be >= 1");
  return true;
}

ArcLengthSummary bulgeArcLengthAdaptive(const BulgeSegment& s,
                                        const AdaptiveArcLengthOptions& options) {
  assert(s.validate(nullptr));
  assert(options.validate(nullptr));
  BulgeSegment unit;
  const double m = normalise(s, unit);
  const DerivativePoly p = derivativePoly(unit);
  // |C'| can only kink where both components vanish, so where either does is a safe place to
  // split; u = 1/2 is one for every symmetric segment.
  Cuts cuts;
  cuts.push(0.0);
  cuts.push(1.0);
  appendUnitRoots(p.x0, p.x1, p.x2, cuts);
  appendUnitRoots(p.y0, p.y1, p.y2, cuts);
  // The chord bounds the length from below, the 16-point rule estimates it: together a safe
  // absolute tolerance.
  const double tol = options.relativeTolerance * std::max(unit.d, applyRule(p, kUnitRule));
  AdaptiveState st{p, options.maxDepth, options.maxIntervals};
  double length = 0.0;
  for (int i = 0; i + 1 < cuts.count; ++i) {
    const double lo = cuts.u[i], hi = cuts.u[i + 1];
    if (hi - lo <= 1e-15) continue;
    length += adaptive(st, lo, hi, gauss8(p, lo, hi), tol * (hi - lo), 0);
  }
  return {m * length, m * st.errorSum, st.intervals, st.converged};
}

double bulgeArcLength(double d, double a, double alpha) {
  return bulgeArcLengthAdaptive(BulgeSegment{d, a, alpha}).length;
}

std::vector<glm::dvec2> sampleBulge(const BulgeSegment& s, int count, BulgeSampling sampling) {
  assert(s.validate(nullptr));
  assert(count >= 2);
  std::vector<glm::dvec2> points(count);
  if (sampling == BulgeSampling::kUniformParameter) {
    for (int i = 0; i < count; ++i) points[i] = bulgePoint(s, double(i) / (count - 1));
  } else {
    // Cumulative length on a fine parameter grid, then Newton (bisection-guarded) for u in the
    // sub-interval that holds each target length.
    constexpr int kCells = 256;
    const DerivativePoly p = derivativePoly(s);
    std::vector<double> cumulative(kCells + 1, 0.0);
    for (int j = 0; j < kCells; ++j)
      cumulative[j + 1] = cumulative[j] + gauss8(p, double(j) / kCells, double(j + 1) / kCells);
    const double total = cumulative[kCells];
    for (int i = 0; i < count; ++i) {
      const double target = total * i / (count - 1);
      const int j = int(std::upper_bound(cumulative.begin() + 1, cumulative.end() - 1, target) -
                        cumulative.begin()) -
                    1;
      double lo = double(j) / kCells, hi = double(j + 1) / kCells;
      const double base = cumulative[j];
      const double cellLength = cumulative[j + 1] - base;
      double u = cellLength > 0.0 ? lo + (hi - lo) * (target - base) / cellLength : lo;
      for (int it = 0; it < 60; ++it) {
        const double g = base + gauss8(p, double(j) / kCells, u) - target;
        if (std::abs(g) <= 1e-13 * std::max(total, 1e-300)) break;
        if (g < 0.0)
          lo = u;
        else
          hi = u;
        const double v = p.speed(u);
        double next = v > 0.0 ? u - g / v : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (hi - lo <= 1e-16) break;
        u = next;
      }
      points[i] = bulgePoint(s, u);
    }
  }
  points.front() = {0.0, 0.0};
  points.back() = {s.d, 0.0};
  return points;
}

std::vector<glm::dvec2> sampleBulge(double d, double a, double alpha, int count,
                                    BulgeSampling sampling) {
  return sampleBulge(BulgeSegment{d, a, alpha}, count, sampling);
}

std::vector<glm::dvec2> sampleAsymmetricBulge(double d, double a, double alpha,
                                              const BulgeAsymmetry& asymmetry, int count,
                                              BulgeSampling sampling) {
  return sampleBulge(BulgeSegment{d, a, alpha, asymmetry}, count, sampling);
}

}  // namespace mimic
