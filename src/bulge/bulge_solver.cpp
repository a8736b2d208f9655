#include "mimic/bulge/bulge_solver.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mimic {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// k such that (d/k, a/k) lies in the table box (1 when it already does). Requires
// a <= maxAmplitudeRatio·d.
double tableScale(const ArcLengthTable& t, double d, double a) {
  const ArcLengthTable::Options& o = t.options();
  const double kLo = std::max(d / o.dMax, a / o.aMax);
  const double kHi = d / o.dMin;
  return std::clamp(1.0, std::min(kLo, kHi), kHi);
}

// First crossing of `target` by a piecewise-linear profile, and its slope there.
struct Estimate {
  double x = kNaN;
  double slope = kNaN;
  bool found = false;
};

// Walks the breakpoints x0 < x1 < ... handed to `visit` and stops at the first segment whose
// end reaches the target.
class CrossingScan {
 public:
  CrossingScan(double x0, double v0, double target) : x_(x0), v_(v0), target_(target) {
    if (v0 >= target) result_ = {x0, kNaN, true};
  }
  bool done() const { return result_.found; }
  void next(double x, double v) {
    if (result_.found || !(x > x_)) return;
    if (v >= target_) {
      const double slope = (v - v_) / (x - x_);
      result_ = {x_ + (target_ - v_) / slope, slope, true};
    } else {
      lastSlope_ = (v - v_) / (x - x_);
    }
    x_ = x;
    v_ = v;
  }
  Estimate result() const {
    if (result_.found) return result_;
    return {x_, lastSlope_, false};
  }

 private:
  double x_, v_, target_;
  double lastSlope_ = kNaN;
  Estimate result_;
};

// Table inverse along α at fixed (d, a), read at scale k: S(α) = k·slice(α).
Estimate angleEstimate(const ArcLengthTable::AlphaSlice& slice, double k, double lo, double hi,
                       double target) {
  CrossingScan scan(lo, k * slice.at(lo), target);
  const double step = slice.alphaStep;
  for (int n = int(std::floor(lo / step)) + 1;
       n < slice.alphaCount && n * step < hi && !scan.done(); ++n)
    scan.next(n * step, k * slice.atNode(n));
  scan.next(hi, k * slice.at(hi));
  return scan.result();
}

// Table inverse along a at fixed (d, alpha), read at scale k, for a in [from, to].
Estimate amplitudeEstimate(const ArcLengthTable& t, double k, double d, double alpha, double from,
                           double to, double target) {
  const double dk = d / k;
  const double step = t.options().aStep;
  const double lo = from / k, hi = std::min(to / k, t.options().aMax);
  CrossingScan scan(from, k * t.lookup(dk, lo, alpha), target);
  for (int n = int(std::floor(lo / step)) + 1; n < t.aCount() && n * step < hi && !scan.done(); ++n)
    scan.next(k * n * step, k * t.lookup(dk, n * step, alpha));
  scan.next(k * hi, k * t.lookup(dk, hi, alpha));
  return scan.result();
}

struct Root {
  double x = kNaN;
  double fx = kNaN;
  int evaluations = 0;
  bool converged = false;
  bool atLimit = false;  // f(hi) < 0 with hi an unbracketed limit
};

// Solves f(x) = 0 on [lo, hi] for f increasing across the bracket: f(lo) = flo < 0 and either
// f(hi) = fhi > 0 or fhi = NaN (hi is only a limit, f there unknown). Secant steps from the
// table's guess and slope; regula falsi with periodic bisection once bracketed, so it always
// converges.
template <class F>
Root refine(F&& f, double lo, double flo, double hi, double fhi, double x0, double slope0,
            double tolerance, int maxEvaluations) {
  const double limit = hi;
  Root best;
  double x = std::clamp(std::isfinite(x0) ? x0 : 0.5 * (lo + hi), lo, hi);
  double xPrev = kNaN, fPrev = kNaN;
  double checkpointWidth = hi - lo;
  for (int e = 1; e <= maxEvaluations; ++e) {
    const double fx = f(x);
    if (!(std::abs(fx) >= std::abs(best.fx))) best = {x, fx, e, false, false};
    best.evaluations = e;
    if (std::abs(fx) <= tolerance) {
      best.converged = true;
      return best;
    }
    if (fx < 0.0) {
      lo = x;
      flo = fx;
    } else {
      hi = x;
      fhi = fx;
    }
    const bool bracketed = !std::isnan(fhi);
    if (!bracketed && x >= limit) {
      best = {x, fx, e, false, true};
      return best;
    }
    const double slope = std::isfinite(fPrev) && x != xPrev ? (fx - fPrev) / (x - xPrev) : slope0;
    double next = slope > 0.0 && std::isfinite(slope) ? x - fx / slope : kNaN;
    if (bracketed) {
      if (!(next > lo && next < hi)) next = lo - flo * (hi - lo) / (fhi - flo);
      if (e % 3 == 0) {
        if (hi - lo > 0.5 * checkpointWidth) next = 0.5 * (lo + hi);
        checkpointWidth = hi - lo;
      }
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (hi - lo <= 1e-15 * std::max(std::abs(lo), std::abs(hi))) return best;
    } else {
      next = next > x ? std::min(next, limit) : limit;
    }
    xPrev = x;
    fPrev = fx;
    x = next;
  }
  return best;
}

BulgeSolution invalid(const std::string& message) {
  BulgeSolution s;
  s.status = BulgeStatus::kInvalidInput;
  s.message = message;
  return s;
}

std::string checkQuery(const ArcLengthTable& table, const BulgeQuery& q) {
  const std::pair<const char*, double> values[] = {{"d", q.d},
                                                   {"dReal", q.dReal},
                                                   {"a", q.a},
                                                   {"alphaMin", q.alphaMin},
                                                   {"alphaMax", q.alphaMax}};
  for (const auto& [name, v] : values)
    if (!std::isfinite(v)) return std::string(name) + " is not finite";
  if (q.d <= 0.0) return "d must be > 0, got " + fmt(q.d);
  if (q.dReal <= 0.0) return "dReal must be > 0, got " + fmt(q.dReal);
  if (q.a < 0.0) return "a must be >= 0, got " + fmt(q.a);
  const double tableMax = table.options().alphaMax;
  if (q.alphaMin < 0.0 || q.alphaMin > q.alphaMax || q.alphaMax > tableMax * (1.0 + 1e-12))
    return "need 0 <= alphaMin <= alphaMax <= " + fmt(tableMax) + " (the table's range), got [" +
           fmt(q.alphaMin) + ", " + fmt(q.alphaMax) + "]";
  return {};
}

}  // namespace

const char* toString(BulgeStatus status) {
  switch (status) {
    case BulgeStatus::kOk:
      return "ok";
    case BulgeStatus::kScaled:
      return "scaled";
    case BulgeStatus::kFlat:
      return "flat";
    case BulgeStatus::kReducedAmplitude:
      return "reduced-amplitude";
    case BulgeStatus::kClamped:
      return "clamped";
    case BulgeStatus::kInvalidInput:
      return "invalid-input";
  }
  return "?";
}

const char* toString(BulgeBranch branch) {
  switch (branch) {
    case BulgeBranch::kNone:
      return "none";
    case BulgeBranch::kAngle:
      return "angle";
    case BulgeBranch::kAmplitude:
      return "amplitude";
  }
  return "?";
}

bool BulgeSolverOptions::validate(std::string* error) const {
  auto failWith = [&](const char* message) {
    if (error) *error = message;
    return false;
  };
  if (!(relativeTolerance > 0.0 && relativeTolerance < 0.1))
    return failWith("solver relativeTolerance must be in (0, 0.1)");
  if (maxEvaluations < 1 || maxEvaluations > 1000)
    return failWith("solver maxEvaluations must be in [1, 1000]");
  if (!(quadratureTolerance > 0.0 && quadratureTolerance <= 0.01 * relativeTolerance))
    return failWith("solver quadratureTolerance must be in (0, relativeTolerance / 100]");
  return true;
}

BulgeSolution solveBulge(const ArcLengthTable& table, const BulgeQuery& query,
                         const BulgeSolverOptions& options) {
  std::string error;
  if (!options.validate(&error)) return invalid(error);
  error = checkQuery(table, query);
  if (!error.empty()) return invalid(error);

  const double d = query.d, target = query.dReal;
  const double alphaMin = query.alphaMin;
  const double alphaMax = std::min(query.alphaMax, table.options().alphaMax);
  const BulgeAsymmetry asymmetry = table.options().asymmetry;

  BulgeSolution out;
  out.converged = true;
  if (target <= d) {
    // Arc length can never be below the chord: the skin stays flat.
    out.a = 0.0;
    out.alpha = alphaMin;
    out.length = out.tableLength = d;
    out.status = BulgeStatus::kFlat;
    return out;
  }

  const double aLimit = table.maxAmplitudeRatio() * d;
  double a = query.a;
  bool clamped = false;
  if (a > aLimit) {
    a = aLimit;
    clamped = true;
    out.message = "a = " + fmt(query.a) + " exceeds the table's reach " + fmt(aLimit) +
                  " (aMax/dMin times d); clamped";
  }

  AdaptiveArcLengthOptions quadrature;
  quadrature.relativeTolerance = options.quadratureTolerance;
  auto exact = [&](double amplitude, double angle) {
    ++out.evaluations;
    return bulgeArcLengthAdaptive(BulgeSegment{d, amplitude, angle, asymmetry}, quadrature).length;
  };
  const double tolerance = options.relativeTolerance * target;

  double k = tableScale(table, d, a);
  const ArcLengthTable::AlphaSlice slice = table.alphaSlice(d / k, a / k);
  const double tableAtMax = k * slice.at(alphaMax);
  const double tableAtMin = k * slice.at(alphaMin);
  // Branch decisions on the exact S when polishing, so that the bracket below is a true one.
  const double atMax = options.polish ? exact(a, alphaMax) : tableAtMax;
  double atMin = tableAtMin;
  if (options.polish && atMax >= target) {
    // A symmetric segment with α = 0 and a <= 3d is the straight chord.
    atMin = asymmetry.isSymmetric() && alphaMin == 0.0 && a <= 3.0 * d ? d : exact(a, alphaMin);
  }

  bool reduced = false;
  Estimate guess;
  double lo, flo, hi, fhi;
  if (atMax >= target && atMin <= target) {
    out.branch = BulgeBranch::kAngle;
    out.a = a;
    guess = angleEstimate(slice, k, alphaMin, alphaMax, target);
    lo = alphaMin;
    hi = alphaMax;
    flo = atMin - target;
    fhi = atMax - target;
  } else {
    out.branch = BulgeBranch::kAmplitude;
    out.alpha = alphaMax;
    if (atMax >= target) {
      // Loop at rest: a shorter tangent at the steepest angle reaches the target.
      reduced = true;
      guess = amplitudeEstimate(table, k, d, alphaMax, 0.0, a, target);
      lo = 0.0;
      flo = d - target;
      hi = a;
      fhi = atMax - target;
    } else {
      guess = amplitudeEstimate(table, k, d, alphaMax, a, aLimit, target);
      // Out of table amplitudes at this scale: read the table at a smaller d, where a/d
      // reaches further, but no smaller than needed (interpolation is coarser there).
      const double kHi = d / table.options().dMin;
      while (!guess.found && k < kHi) {
        k = std::min(2.0 * k, kHi);
        guess = amplitudeEstimate(table, k, d, alphaMax, a, aLimit, target);
      }
      lo = a;
      flo = atMax - target;
      hi = aLimit;
      fhi = kNaN;
    }
  }
  out.scale = k;

  const bool angle = out.branch == BulgeBranch::kAngle;
  double x = guess.x;
  double length = kNaN;
  if (!options.polish) {
    if (!guess.found) {
      x = hi;
      clamped = true;
    }
    out.converged = true;
  } else if (flo >= 0.0 || fhi == 0.0) {
    x = flo >= 0.0 ? lo : hi;  // an end of the bracket is already a root
    length = (flo >= 0.0 ? flo : fhi) + target;
  } else {
    auto f = [&](double v) { return (angle ? exact(a, v) : exact(v, alphaMax)) - target; };
    const Root r =
        refine(f, lo, flo, hi, fhi, guess.x, guess.slope, tolerance, options.maxEvaluations);
    x = r.x;
    length = r.fx + target;
    out.converged = r.converged;
    if (r.atLimit) {
      clamped = true;
      out.converged = true;
    }
  }
  if (angle)
    out.alpha = x;
  else
    out.a = x;

  out.tableLength = k * table.lookup(d / k, out.a / k, out.alpha);
  out.length = options.polish ? length : out.tableLength;
  if (clamped && out.length < target - tolerance) {
    if (!out.message.empty()) out.message += "; ";
    out.message += "dReal = " + fmt(target) + " is beyond reach: at most " + fmt(out.length) +
                   " with a <= " + fmt(aLimit) + " (aMax/dMin times d)";
  }
  if (clamped)
    out.status = BulgeStatus::kClamped;
  else if (reduced)
    out.status = BulgeStatus::kReducedAmplitude;
  else if (k != 1.0)
    out.status = BulgeStatus::kScaled;
  else
    out.status = BulgeStatus::kOk;
  return out;
}

}  // namespace mimic
