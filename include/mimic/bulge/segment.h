#pragma once
// BulgeSegment: the planar cubic Hermite curve that models the cross-section of a wrinkle's
// bulge (Viaud & Yahia 1992, §5.1, eqs. 11–13), its arc length S(d, a, α) and its sampling.
//
// Frame and convention (Mimic's reading of eqs. 11–12): P0 = (0, 0), P1 = (d, 0). The control
// points are P0' = (a cos α, a sin α) and P1' = (d − a cos α, a sin α). C is the cubic Hermite
// segment with C(0) = P0, C(1) = P1, C'(0) = P0' − P0 and C'(1) = P1 − P1', so the curve
// leaves P0 rising at angle α, comes back down into P1 at angle α, and bulges toward +y.
// a = 0 (or α = 0 with a ≤ 3d) gives the straight chord of length d. The tangents are the raw
// Hermite derivatives, not Bézier control legs: a = d is the uniformly parametrised chord.
//
// Asymmetric segments (nasolabial fold: steep on one side, shallow on the other) keep the start
// tangent and change the end one: C'(1) = λ·a·(cos μα, −sin μα) with λ = amplitudeRatio and
// μ = angleRatio. λ = μ = 1 is the symmetric segment above.
//
// Units: d and a in millimetres (any length unit works: S is homogeneous of degree 1,
// S(kd, ka, α) = k·S(d, a, α)), α in radians. Functions taking a segment assert that it is
// valid (see BulgeSegment::validate); check outside data with validate first.

#include <string>
#include <vector>

#include <glm/vec2.hpp>

namespace mimic {

struct BulgeAsymmetry {
  double amplitudeRatio = 1.0;  // λ: |C'(1)| = λ·a. Finite, > 0.
  double angleRatio = 1.0;  // μ: the end tangent makes angle μ·α with the chord. Finite, > 0.

  bool isSymmetric() const { return amplitudeRatio == 1.0 && angleRatio == 1.0; }
  // False (and a message naming the field) for non-finite or non-positive ratios.
  bool validate(std::string* error) const;

  // Mimic's default fold: the start (P0) side rises at α with amplitude a; the end side is
  // twice as shallow (μ = 0.5) and 1.5 times longer (λ = 1.5), so the crest leans toward P0
  // and the skin comes down gently toward P1, like the cheek over the nasolabial furrow.
  static BulgeAsymmetry nasolabial() { return {1.5, 0.5}; }
};

struct BulgeSegment {
  double d = 1.0;      // chord length |P0P1|, > 0
  double a = 0.0;      // tangent amplitude, >= 0
  double alpha = 0.0;  // tangent angle at P0 relative to the chord, radians, in [0, π]
  BulgeAsymmetry asymmetry{};

  // False (and a message naming the field) for non-finite values, d <= 0, a < 0, α outside
  // [0, π] or an invalid asymmetry.
  bool validate(std::string* error) const;
};

// C'(0) and C'(1).
glm::dvec2 bulgeStartTangent(const BulgeSegment& s);
glm::dvec2 bulgeEndTangent(const BulgeSegment& s);

// C(u) and C'(u) for u in [0, 1].
glm::dvec2 bulgePoint(const BulgeSegment& s, double u);
glm::dvec2 bulgeDerivative(const BulgeSegment& s, double u);

// S by the fixed 16-point Gauss–Legendre rule: 16 evaluations of |C'|. A symmetric segment
// is integrated on [0, 1/2] and doubled (|C'| is mirror-symmetric, and the cusp it has when
// a cos α = 3d sits at u = 1/2); an asymmetric one on [0, 1]. Relative error
// below 1e-5 for α <= π/2 and a cos α < 2.5d, up to about 0.6 % near cusps and loops (1.3 %
// for the nasolabial family): fast, but bulgeArcLengthAdaptive is the reference.
double bulgeArcLengthGauss16(const BulgeSegment& s);

struct AdaptiveArcLengthOptions {
  double relativeTolerance = 1e-12;  // on the whole length; in [1e-15, 1)
  int maxDepth = 48;                 // bisection levels per starting interval; in [1, 60]
  int maxIntervals = 4096;           // accepted intervals in all (typical: 3 to 40); >= 1
  bool validate(std::string* error) const;
};

struct ArcLengthSummary {
  double length = 0.0;
  double errorEstimate = 0.0;  // sum of |coarse − fine| over the accepted intervals
  int intervals = 0;           // accepted intervals
  bool converged = false;      // false if an interval hit maxDepth or the budget ran out
};

// S by adaptive Gauss–Legendre quadrature (the reference): the intervals between the roots of
// C'x and C'y in (0, 1) (where |C'| can kink) are bisected until an 8-point rule and the sum of
// its two halves agree to the tolerance.
ArcLengthSummary bulgeArcLengthAdaptive(const BulgeSegment& s,
                                        const AdaptiveArcLengthOptions& options = {});

// S(d, a, α) of the symmetric segment by adaptive quadrature (eq. 13).
double bulgeArcLength(double d, double a, double alpha);

enum class BulgeSampling {
  kUniformParameter,  // u_i = i / (count − 1)
  kUniformArcLength,  // equal arc length between consecutive points (to about 1e-9 of S)
};

// `count` >= 2 points along C from P0 to P1 inclusive, in the segment's frame (P0 at the origin,
// P1 at (d, 0), bulge toward +y): where the in-between vertices of a bulged wrinkle go.
std::vector<glm::dvec2> sampleBulge(const BulgeSegment& s, int count,
                                    BulgeSampling sampling = BulgeSampling::kUniformArcLength);
// The symmetric segment (d, a, α), and the asymmetric one with the given λ, μ.
std::vector<glm::dvec2> sampleBulge(double d, double a, double alpha, int count,
                                    BulgeSampling sampling = BulgeSampling::kUniformArcLength);
std::vector<glm::dvec2> sampleAsymmetricBulge(
    double d, double a, double alpha, const BulgeAsymmetry& asymmetry, int count,
    BulgeSampling sampling = BulgeSampling::kUniformArcLength);

}  // namespace mimic
