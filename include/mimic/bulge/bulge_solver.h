#pragma once
// solveBulge: the inverse of S (Viaud & Yahia 1992, end of §5.1). Given the chord d, the target
// arc length dReal (eq. 10) and the current tangent amplitude a, find (a, α) such that the
// segment's arc length is dReal.
//
// The paper's rule, generalised to an angle range [alphaMin, alphaMax] (0 and π/2 in 2D; on a
// curved surface alphaMax = alphaMin + π/2 inside the table's [0, π]):
//   * dReal <= d: no bulge. a = 0, α = alphaMin, length d (status kFlat).
//   * S(d, a, alphaMax) >= dReal: keep a, solve α in [alphaMin, alphaMax]. S is not monotone in
//     α everywhere (it is on [0, π/2] for a/d below about 46, and peaks near α ≈ 0.65π beyond
//     π/2), so the solver returns the root next to the first crossing of the tabulated profile.
//   * otherwise: the roll is as steep as allowed, so α = alphaMax and a grows (S is increasing
//     in a at fixed α), up to maxAmplitudeRatio·d (aMax/dMin = 100 with the paper grid); past
//     that the result is clamped there and status is kClamped.
//   * if even α = alphaMin overshoots (S(d, a, alphaMin) > dReal: a loop at rest, a cos α > 3d
//     in 2D), a is reduced instead, at α = alphaMax (status kReducedAmplitude).
// The first guess always comes from the table, exactly inverted (trilinear interpolation is
// piecewise linear along each branch). With Options::polish (the default) that guess seeds a
// bracketed secant / regula falsi iteration on the exact S (adaptive Gauss–Legendre), so the
// result meets relativeTolerance anywhere. Without it the result is the paper's method alone:
// fast, but off by up to tens of percent at small d (see docs/bulge.md).
//
// d or a outside the table box is answered through homogeneity, S(kd, ka, α) = k·S(d, a, α):
// the table is read at (d/k, a/k) (status kScaled). Never throws, never returns NaN for valid
// input; invalid input (non-finite, d <= 0, dReal <= 0, a < 0, bad angle range) gives
// kInvalidInput with a message and a = α = 0.

#include <limits>
#include <numbers>
#include <string>

#include "mimic/bulge/arc_length_table.h"
#include "mimic/bulge/segment.h"

namespace mimic {

enum class BulgeStatus {
  kOk,                // solved inside the table box
  kScaled,            // solved, the table read at (d/k, a/k) by homogeneity
  kFlat,              // dReal <= d: straight chord
  kReducedAmplitude,  // the given a was too long even at alphaMin; a reduced at alphaMax
  kClamped,           // dReal beyond reach: a = maxAmplitudeRatio·d, length < dReal
  kInvalidInput,
};

enum class BulgeBranch {
  kNone,       // flat or invalid
  kAngle,      // a kept, α solved
  kAmplitude,  // α = alphaMax, a solved
};

const char* toString(BulgeStatus status);
const char* toString(BulgeBranch branch);

struct BulgeQuery {
  double d = 1.0;      // chord |P0P1|, > 0
  double dReal = 1.0;  // target arc length, > 0
  double a = 1.0;      // current tangent amplitude, >= 0 (a = d: the uniformly parametrised chord)
  double alphaMin = 0.0;
  double alphaMax = std::numbers::pi / 2;  // <= the table's alphaMax
};

struct BulgeSolverOptions {
  bool polish = true;                 // refine the table's answer on the exact S
  double relativeTolerance = 1e-5;    // polish stops when |S − dReal| <= this · dReal
  int maxEvaluations = 60;            // exact arc lengths per solve, at most
  double quadratureTolerance = 1e-8;  // relative, for those arc lengths
  bool validate(std::string* error) const;
};

struct BulgeSolution {
  double a = 0.0;
  double alpha = 0.0;
  // Arc length of the returned segment: exact (adaptive quadrature) when polished, the table's
  // interpolated value otherwise.
  double length = std::numeric_limits<double>::quiet_NaN();
  double tableLength = std::numeric_limits<double>::quiet_NaN();  // table's value there
  BulgeStatus status = BulgeStatus::kInvalidInput;
  BulgeBranch branch = BulgeBranch::kNone;
  double scale = 1.0;      // k used to read the table
  int evaluations = 0;     // exact arc-length evaluations spent
  bool converged = false;  // polish met the tolerance (always true when not polishing)
  std::string message;     // why, for kInvalidInput and kClamped

  bool ok() const { return status != BulgeStatus::kInvalidInput; }
};

BulgeSolution solveBulge(const ArcLengthTable& table, const BulgeQuery& query,
                         const BulgeSolverOptions& options = {});

}  // namespace mimic
