#pragma once
// Cylinder fitting (Viaud & Yahia 1992, §3.1, eqs. 1-7): the cylinder onto which a wrinkle mask
// or a face is projected before it is flattened.
//
// A cylinder is an axis line (a point G on it and a direction d) and a radius r. The fit
// minimises E = sum_i r_i^2 over the input points P_i (millimetres), with residuals
//
//   Paper (eq. 1):  r_i = |GP_i ^ d|^2 - r^2 |d|^2        (mm^2 |d|^2)
//   Normalized:     r_i = |GP_i ^ d|^2 / |d|^2 - r^2      (mm^2)
//
// where ^ is the cross product, so |GP_i ^ d| / |d| is the distance from P_i to the axis. The
// paper's residual scales with |d|^2 and so biases the axis toward the coordinate axis whose
// component of d is held fixed; the normalised residual is the squared distance to the axis
// minus r^2, the same function of the cylinder whatever d's length: a deliberate modernisation,
// selectable with CylinderFitOptions::energy (docs/cylinder.md derives both and their gradients).
//
// Parameterisation and gauge (as in the paper): one coordinate k of d is held at its initial
// value (by default the largest-magnitude component of the unit initial axis), the other two are
// free: d = (alpha, beta, Z0) up to permutation. That fixes d's scale and requires the answer
// not to be (near) orthogonal to that coordinate axis. G may slide along the axis without changing
// E, so G's coordinate k is held at the points' centroid: G moves in the plane x_k = c_k, which
// every admissible d (d_k = Z0 != 0) crosses. The reported origin is then moved to the point of the
// axis nearest the centroid.
//
// Errors (Expected): fewer than 5 points, a non-finite point, all points coincident or on one
// line, invalid options, an invalid initial cylinder (non-finite, zero axis, radius <= 0), a
// fixed coordinate whose axis is more than maxAngleToFixedAxisDeg from the initial axis. A solve
// that runs but lands on an unusable cylinder (start orthogonal to the answer, radius <= 0 or huge
// against the points' extent, solver failure) is not an Error: the summary says so in `usable`,
// `badStart` and `warnings`, so a caller can show the user what went wrong with their start.
//
// Ceres Solver minimises the energy (Levenberg-Marquardt by default, the paper's conjugate
// gradients on request) with the analytic Jacobian below; Ceres does not appear in this header.

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/util/expected.h"

namespace mimic {

struct Cylinder {
  glm::dvec3 origin{0.0};  // a point on the axis, mm
  // Direction: unit length in results, any non-zero length as input.
  glm::dvec3 axis{0.0, 1.0, 0.0};
  double radius = 0.0;  // mm, > 0
};

// Checks a user-supplied cylinder: finite, non-zero axis, finite radius > 0. The error names
// `what` ("initial cylinder", "--init") and the problem.
Status checkCylinder(const Cylinder& cylinder, const std::string& what);

enum class CylinderEnergy { Paper, Normalized };
enum class FixedCoordinate { Auto, X, Y, Z };
enum class CylinderMinimizer { LevenbergMarquardt, ConjugateGradient };

const char* toString(CylinderEnergy energy);  // "paper", "normalized"
Expected<CylinderEnergy> parseCylinderEnergy(const std::string& name);

struct CylinderFitOptions {
  CylinderEnergy energy = CylinderEnergy::Paper;
  // Auto: the largest-magnitude component of the unit initial axis (at least 1/sqrt(3)).
  FixedCoordinate fixedCoordinate = FixedCoordinate::Auto;
  // LevenbergMarquardt is Ceres' trust-region solver; ConjugateGradient is Ceres' nonlinear
  // conjugate gradients with a line search, the method the paper used (slower, needs more
  // iterations).
  CylinderMinimizer minimizer = CylinderMinimizer::LevenbergMarquardt;
  int maxIterations = 200;
  double functionTolerance = 1e-12;   // Ceres: relative decrease of E
  double gradientTolerance = 1e-12;   // Ceres: max-norm of the gradient step, points at unit extent
  double parameterTolerance = 1e-12;  // Ceres: relative step size
  int numThreads = 1;                 // residual evaluation threads

  // Bad-start and sanity thresholds (see docs/cylinder.md, "Detecting a bad start").
  // The start is reported bad when the final axis makes more than this angle with the
  // coordinate axis k that was held fixed (d_k collapsing against the free components); a
  // start already that far from its fixed coordinate axis is an Error.
  double maxAngleToFixedAxisDeg = 75.0;
  // A final axis turned further than this from the initial one is warned about.
  double warnAxisTurnDeg = 45.0;
  // The radius must lie in (0, maxRadiusToExtent * extent], extent = largest distance of a
  // point to the centroid; beyond it the data are near planar or the solve ran away.
  double maxRadiusToExtent = 50.0;
  // RMS radial residual above this fraction of the radius is warned about as a poor fit (a
  // face is no cylinder: expect a few percent). It also prompts the bad-start probe: when the
  // automatic start's circle fits find less than half this fit's RMS, the start was bad.
  double warnRelativeRms = 0.10;
  // Points spanning less than this angle around the axis are warned about as near planar: the
  // radius is then poorly determined (and the algebraic energies prefer a finite one).
  double warnArcDeg = 20.0;

  bool validate(std::string* error) const;
};

struct CylinderFitSummary {
  Cylinder initial;   // the start actually used: unit axis, origin moved into the gauge plane
  Cylinder cylinder;  // origin: point of the axis nearest the centroid; unit axis; radius > 0
  CylinderEnergy energy = CylinderEnergy::Paper;
  int fixedCoordinate = 0;    // 0, 1, 2 for x, y, z
  double fixedValue = 0.0;    // Z0: d's fixed component (d is the unit initial axis at the start)
  glm::dvec3 direction{0.0};  // final d, unnormalised, as the solver left it

  size_t pointCount = 0;
  double rmsRadialResidual = 0.0;  // sqrt(mean (|P_i - axis| - r)^2), mm
  double maxRadialResidual = 0.0;  // max |P_i - axis| - r|, mm
  double initialEnergy = 0.0;      // E at the start, in the chosen energy's units
  double finalEnergy = 0.0;
  double axisTurnDeg = 0.0;  // angle between the initial and final axes (lines), degrees
  double arcDeg = 0.0;       // angle the points span around the final axis (360: all round)

  std::string termination;  // Ceres' termination type: CONVERGENCE, NO_CONVERGENCE, FAILURE, ...
  std::string message;      // Ceres' message
  int iterations = 0;       // accepted + rejected steps
  double solveSeconds = 0.0;

  bool converged = false;  // Ceres reported CONVERGENCE
  bool badStart = false;   // the start was too far from the answer (see maxAngleToFixedAxisDeg)
  bool usable = false;     // finite, sane radius, not a bad start, solver did not fail
  std::vector<std::string> warnings;  // one sentence each; the first says why when !usable
};

// Fits starting from `initial` (from the user, or landmarks). Errors: see the contract above.
Expected<CylinderFitSummary> fitCylinder(const std::vector<glm::dvec3>& points,
                                         const Cylinder& initial,
                                         const CylinderFitOptions& options = {});
Expected<CylinderFitSummary> fitCylinder(const std::vector<glm::vec3>& points,
                                         const Cylinder& initial,
                                         const CylinderFitOptions& options = {});
// Fits starting from estimateInitialCylinder(points).
Expected<CylinderFitSummary> fitCylinder(const std::vector<glm::dvec3>& points,
                                         const CylinderFitOptions& options = {});
Expected<CylinderFitSummary> fitCylinder(const std::vector<glm::vec3>& points,
                                         const CylinderFitOptions& options = {});

// Automatic start. Candidate axes: the three principal directions of the points and the
// direction of least curvature of a quadratic height field fitted over the plane of the two
// largest principal directions (the right axis for a near-planar face patch). For each, a
// linear (Kasa) circle fit of the points projected along the axis gives centre and radius; the
// candidate with the smallest RMS radial residual wins. Errors as for fitCylinder, or when no
// candidate gives a finite circle.
Expected<Cylinder> estimateInitialCylinder(const std::vector<glm::dvec3>& points);

// --- The energy and its derivatives, Ceres-free (used by the solver, tests and docs) ---

// d r_i / d(G, d, r) for one point, with G = (x, y, z) and d the full 3-vector (the solver drops
// the column of the fixed coordinate).
struct CylinderResidualJacobian {
  glm::dvec3 dG{0.0};
  glm::dvec3 dD{0.0};
  double dR = 0.0;
};

// r_i for point p (see the top of this file); fills `jacobian` when non-null.
double cylinderResidual(const glm::dvec3& p, const glm::dvec3& g, const glm::dvec3& d, double r,
                        CylinderEnergy energy, CylinderResidualJacobian* jacobian = nullptr);

// E = sum_i r_i^2.
double cylinderEnergy(const std::vector<glm::dvec3>& points, const glm::dvec3& g,
                      const glm::dvec3& d, double r, CylinderEnergy energy);

// The paper's gradient, eqs. 2-7 exactly as printed (after the derivation in docs/cylinder.md
// confirmed their signs): dE/dx, dE/dy, dE/dz, dE/d alpha, dE/d beta for every component of d
// (eqs. 5-6 with i, j generalised to the basis vector of each component), dE/dr.
struct CylinderEnergyGradient {
  glm::dvec3 dG{0.0};
  glm::dvec3 dD{0.0};
  double dR = 0.0;
};
CylinderEnergyGradient paperEnergyGradient(const std::vector<glm::dvec3>& points,
                                           const glm::dvec3& g, const glm::dvec3& d, double r);

// Compares the solver's analytic Jacobian (the Ceres cost function the fit uses) with Ceres'
// own numeric differentiation (ceres::NumericDiffCostFunction, Ridders' method) at (g, d, r).
struct CylinderJacobianCheck {
  size_t rows = 0;
  double maxAbsoluteError = 0.0;
  // max over entries of |analytic - numeric| / max(|numeric|, 1e-8 * largest |entry| of its
  // column): the error relative to the derivative's own size.
  double maxRelativeError = 0.0;
};
Expected<CylinderJacobianCheck> checkCylinderJacobian(const std::vector<glm::dvec3>& points,
                                                      const glm::dvec3& g, const glm::dvec3& d,
                                                      double r, CylinderEnergy energy);

}  // namespace mimic
