#include "mimic/geometry/cylinder_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include <ceres/ceres.h>
#include <Eigen/Dense>
#include <glm/geometric.hpp>

namespace mimic {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kMinPoints = 5;  // G (2) + d (2) + r (1) once the gauges are fixed
constexpr int kChunk = 1024;      // points per Ceres residual block

double toDegrees(double radians) {
  return radians * 180.0 / kPi;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool isFinite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

const char* axisName(int k) {
  return k == 0 ? "x" : k == 1 ? "y" : "z";
}

// Angle between two lines (not oriented vectors), in [0, 90] degrees.
double lineAngleDeg(const glm::dvec3& a, const glm::dvec3& b) {
  const double c = std::abs(glm::dot(glm::normalize(a), glm::normalize(b)));
  return toDegrees(std::acos(std::min(1.0, c)));
}

std::vector<glm::dvec3> toDouble(const std::vector<glm::vec3>& points) {
  return {points.begin(), points.end()};
}

// What the fit needs to know about the point set, and the checks that make it fit-able.
struct PointSet {
  glm::dvec3 centroid{0.0};
  double extent = 0.0;  // largest distance to the centroid
  std::vector<glm::dvec3> centered;
  std::array<glm::dvec3, 3> principal;  // unit eigenvectors, ascending variance
};

Expected<PointSet> analysePoints(const std::vector<glm::dvec3>& points) {
  if (points.size() < kMinPoints)
    return Error{"a cylinder fit needs at least " + std::to_string(kMinPoints) +
                 " points (5 degrees of freedom), got " + std::to_string(points.size())};
  PointSet set;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!isFinite(points[i]))
      return Error{"point " + std::to_string(i) + " has a non-finite coordinate"};
    set.centroid += points[i];
  }
  set.centroid /= double(points.size());
  set.centered.reserve(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const glm::dvec3& p : points) {
    const glm::dvec3 q = p - set.centroid;
    set.centered.push_back(q);
    set.extent = std::max(set.extent, glm::length(q));
    const Eigen::Vector3d e(q.x, q.y, q.z);
    cov += e * e.transpose();
  }
  if (set.extent == 0.0 || set.extent <= 1e-12 * glm::length(set.centroid))
    return Error{"all " + std::to_string(points.size()) + " points coincide"};
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov / double(points.size()));
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
  // A spread across the line below float rounding is no spread: a cylinder through a line is
  // undetermined (any radius, any axis through the line... ).
  if (std::sqrt(lambda[1]) <= 1e-6 * std::sqrt(lambda[2]))
    return Error{"all " + std::to_string(points.size()) + " points lie on one line"};
  for (int c = 0; c < 3; ++c) {
    const Eigen::Vector3d v = eig.eigenvectors().col(c);
    set.principal[c] = glm::normalize(glm::dvec3(v.x(), v.y(), v.z()));
  }
  return set;
}

// Any unit vector orthogonal to unit `a`.
glm::dvec3 anyOrthogonal(const glm::dvec3& a) {
  const glm::dvec3 helper =
      std::abs(a.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, std::abs(a.y) < 0.6 ? 1 : 0, 1);
  return glm::normalize(glm::cross(a, helper));
}

// Linear (Kasa) circle fit of the points projected along `axis`: minimises
// sum (x^2 + y^2 + D x + E y + F)^2. Returns the cylinder in centred coordinates and its RMS
// radial residual, or nothing when the projection has no circle.
struct Candidate {
  Cylinder cylinder;
  double rms = std::numeric_limits<double>::infinity();
};

bool kasaCircle(const PointSet& set, const glm::dvec3& axis, Candidate* out) {
  const glm::dvec3 a = glm::normalize(axis);
  const glm::dvec3 u = anyOrthogonal(a);
  const glm::dvec3 v = glm::cross(a, u);
  const double s = 1.0 / set.extent;  // unit-sized data keep the normal equations conditioned
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const glm::dvec3& q : set.centered) {
    const double x = glm::dot(q, u) * s, y = glm::dot(q, v) * s;
    const Eigen::Vector3d row(x, y, 1.0);
    ata += row * row.transpose();
    atb -= row * (x * x + y * y);
  }
  Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-12) return false;
  const Eigen::Vector3d sol = ldlt.solve(atb);
  const double cx = -0.5 * sol[0], cy = -0.5 * sol[1];
  const double r2 = cx * cx + cy * cy - sol[2];
  if (!(r2 > 0.0) || !std::isfinite(r2)) return false;
  Candidate c;
  c.cylinder.axis = a;
  c.cylinder.origin = (cx * u + cy * v) / s;
  c.cylinder.radius = std::sqrt(r2) / s;
  double sum = 0.0;
  for (const glm::dvec3& q : set.centered) {
    const glm::dvec3 rel = q - c.cylinder.origin;
    const double rho = glm::length(rel - glm::dot(rel, a) * a);
    sum += (rho - c.cylinder.radius) * (rho - c.cylinder.radius);
  }
  c.rms = std::sqrt(sum / double(set.centered.size()));
  if (!std::isfinite(c.rms)) return false;
  *out = c;
  return true;
}

// Direction of least curvature of z = a x^2 + b xy + c y^2 + d x + e y + f over the plane of
// the two largest principal directions: the axis of the cylinder a face patch bends around.
bool leastCurvatureAxis(const PointSet& set, glm::dvec3* axis) {
  const glm::dvec3 t1 = set.principal[2], t2 = set.principal[1], n = set.principal[0];
  const double s = 1.0 / set.extent;
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (const glm::dvec3& q : set.centered) {
    const double x = glm::dot(q, t1) * s, y = glm::dot(q, t2) * s, z = glm::dot(q, n) * s;
    Eigen::Matrix<double, 6, 1> row;
    row << x * x, x * y, y * y, x, y, 1.0;
    ata += row * row.transpose();
    atb += row * z;
  }
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(ata);
  if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-12) return false;
  const Eigen::Matrix<double, 6, 1> k = ldlt.solve(atb);
  Eigen::Matrix2d hessian;
  hessian << 2 * k[0], k[1], k[1], 2 * k[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(hessian);
  const Eigen::Vector2d lambda = eig.eigenvalues();
  const int flat = std::abs(lambda[0]) <= std::abs(lambda[1]) ? 0 : 1;
  const Eigen::Vector2d v = eig.eigenvectors().col(flat);
  const glm::dvec3 a = v[0] * t1 + v[1] * t2;
  if (!isFinite(a) || glm::length(a) < 0.5) return false;
  *axis = glm::normalize(a);
  return true;
}

// The best linear candidate, origin in centred coordinates; rms is infinite when none works.
Candidate bestCandidate(const PointSet& set) {
  std::vector<glm::dvec3> axes(set.principal.begin(), set.principal.end());
  glm::dvec3 flat;
  if (leastCurvatureAxis(set, &flat)) axes.push_back(flat);
  Candidate best;
  for (const glm::dvec3& a : axes) {
    Candidate c;
    if (kasaCircle(set, a, &c) && c.rms < best.rms) best = c;
  }
  return best;
}

Expected<Cylinder> initialCylinder(const PointSet& set) {
  Candidate best = bestCandidate(set);
  if (!std::isfinite(best.rms))
    return Error{"no initial cylinder: no candidate axis gives a circle through the points"};
  best.cylinder.origin += set.centroid;
  return best.cylinder;
}

// One Ceres residual block: residuals r_i for `count` consecutive points, parameter blocks
// G (3), d (3), r (1). The Jacobian is the analytic one of cylinderResidual.
class CylinderCost final : public ceres::CostFunction {
 public:
  CylinderCost(const glm::dvec3* points, int count, CylinderEnergy energy)
      : points_(points), energy_(energy) {
    set_num_residuals(count);
    *mutable_parameter_block_sizes() = {3, 3, 1};
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const glm::dvec3 g(parameters[0][0], parameters[0][1], parameters[0][2]);
    const glm::dvec3 d(parameters[1][0], parameters[1][1], parameters[1][2]);
    const double r = parameters[2][0];
    const int n = num_residuals();
    for (int i = 0; i < n; ++i) {
      CylinderResidualJacobian jac;
      residuals[i] = cylinderResidual(points_[i], g, d, r, energy_, jacobians ? &jac : nullptr);
      if (!std::isfinite(residuals[i])) return false;
      if (!jacobians) continue;
      for (int c = 0; c < 3; ++c) {
        if (jacobians[0]) jacobians[0][3 * i + c] = jac.dG[c];
        if (jacobians[1]) jacobians[1][3 * i + c] = jac.dD[c];
      }
      if (jacobians[2]) jacobians[2][i] = jac.dR;
    }
    return true;
  }

 private:
  const glm::dvec3* points_;
  CylinderEnergy energy_;
};

// The same residuals without derivatives, for Ceres' numeric differentiation.
struct CylinderResidualFunctor {
  const std::vector<glm::dvec3>* points;
  CylinderEnergy energy;
  bool operator()(const double* g, const double* d, const double* r, double* residuals) const {
    const glm::dvec3 gv(g[0], g[1], g[2]), dv(d[0], d[1], d[2]);
    for (size_t i = 0; i < points->size(); ++i)
      residuals[i] = cylinderResidual((*points)[i], gv, dv, r[0], energy);
    return true;
  }
};

int chooseFixedCoordinate(const glm::dvec3& a, FixedCoordinate choice) {
  switch (choice) {
    case FixedCoordinate::X:
      return 0;
    case FixedCoordinate::Y:
      return 1;
    case FixedCoordinate::Z:
      return 2;
    case FixedCoordinate::Auto:
      break;
  }
  int k = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(a[c]) > std::abs(a[k])) k = c;
  return k;
}

void configureSolver(const CylinderFitOptions& options, ceres::Solver::Options* solver) {
  solver->max_num_iterations = options.maxIterations;
  solver->function_tolerance = options.functionTolerance;
  solver->gradient_tolerance = options.gradientTolerance;
  solver->parameter_tolerance = options.parameterTolerance;
  solver->num_threads = options.numThreads;
  solver->logging_type = ceres::SILENT;
  solver->minimizer_progress_to_stdout = false;
  if (options.minimizer == CylinderMinimizer::ConjugateGradient) {
    solver->minimizer_type = ceres::LINE_SEARCH;
    solver->line_search_direction_type = ceres::NONLINEAR_CONJUGATE_GRADIENT;
    solver->nonlinear_conjugate_gradient_type = ceres::POLAK_RIBIERE;
    solver->line_search_type = ceres::WOLFE;
  } else {
    solver->minimizer_type = ceres::TRUST_REGION;
    solver->trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    solver->linear_solver_type = ceres::DENSE_QR;
  }
}

// Angle the points span around the axis (through g, unit axis): the range of their angles
// measured from their mean radial direction; 360 when they surround the axis.
double arcSpanDeg(const std::vector<glm::dvec3>& centered, const glm::dvec3& g,
                  const glm::dvec3& axis) {
  glm::dvec3 mean(0.0);
  for (const glm::dvec3& q : centered) {
    const glm::dvec3 rel = q - g, radial = rel - glm::dot(rel, axis) * axis;
    const double len = glm::length(radial);
    if (len > 0.0) mean += radial / len;
  }
  mean -= glm::dot(mean, axis) * axis;
  if (glm::length(mean) < 1e-3 * double(centered.size())) return 360.0;
  const glm::dvec3 front = glm::normalize(mean), side = glm::cross(axis, front);
  double lo = kPi, hi = -kPi;
  for (const glm::dvec3& q : centered) {
    const glm::dvec3 rel = q - g;
    const double t = std::atan2(glm::dot(rel, side), glm::dot(rel, front));
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return toDegrees(hi - lo);
}

// Residual statistics |distance to axis - r| over the centred points; g, axis centred, axis unit.
void radialResiduals(const std::vector<glm::dvec3>& centered, const glm::dvec3& g,
                     const glm::dvec3& axis, double radius, CylinderFitSummary* summary) {
  double sum = 0.0, worst = 0.0;
  for (const glm::dvec3& q : centered) {
    const glm::dvec3 rel = q - g;
    const double e = std::abs(glm::length(rel - glm::dot(rel, axis) * axis) - radius);
    sum += e * e;
    worst = std::max(worst, e);
  }
  summary->rmsRadialResidual = std::sqrt(sum / double(centered.size()));
  summary->maxRadialResidual = worst;
  summary->arcDeg = arcSpanDeg(centered, g, axis);
}

std::string vecStr(const glm::dvec3& v) {
  return "(" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + ")";
}

// Sanity and bad-start checks on a finished solve; fills warnings, badStart, usable. `a0` is
// the unit initial axis, `d` the solver's final direction.
void judge(const CylinderFitOptions& options, const PointSet& set, const glm::dvec3& a0,
           const glm::dvec3& d, ceres::TerminationType termination, CylinderFitSummary* s) {
  bool usable = true;
  auto reject = [&](std::string why) {
    usable = false;
    s->warnings.insert(s->warnings.begin(), std::move(why));
  };
  if (termination == ceres::FAILURE || termination == ceres::USER_FAILURE)
    reject("the solver failed: " + s->message);
  else if (termination == ceres::NO_CONVERGENCE)
    s->warnings.push_back("the solver did not converge in " + std::to_string(s->iterations) +
                          " iterations: " + s->message);
  if (!isFinite(d) || !(glm::length(d) > 0.0) || !isFinite(s->cylinder.origin) ||
      !std::isfinite(s->cylinder.radius)) {
    reject("the solve diverged to non-finite parameters");
    s->usable = false;
    return;
  }
  const int k = s->fixedCoordinate;
  const double share = std::abs(d[k]) / glm::length(d);
  const double toFixed = toDegrees(std::acos(std::min(1.0, share)));
  if (toFixed > options.maxAngleToFixedAxisDeg) {
    // The paper's parameterisation breaks down: alpha, beta grow without bound against Z0.
    s->badStart = true;
    reject("bad start: the fixed " + std::string(axisName(k)) +
           " component of the axis shrank to " + num(100.0 * share) +
           "% of its length (the axis ended " + num(toFixed) + " deg from the " + axisName(k) +
           " axis): the initial axis was near orthogonal to the cylinder's; restart from axis " +
           vecStr(s->cylinder.axis));
  }
  const double r = s->cylinder.radius;
  if (!(r > 1e-9 * set.extent) || r > options.maxRadiusToExtent * set.extent)
    reject("the radius " + num(r) + " mm is nonsensical for points within " + num(set.extent) +
           " mm of their centroid (near-planar points, or a runaway solve)");
  if (usable && s->arcDeg < options.warnArcDeg)
    s->warnings.push_back("the points span only " + num(s->arcDeg) +
                          " deg around the axis: near-planar data, the radius and axis are "
                          "poorly determined");
  if (s->axisTurnDeg > options.warnAxisTurnDeg)
    s->warnings.push_back("the axis turned " + num(s->axisTurnDeg) +
                          " deg from the initial one: the start was far from the answer");
  if (usable && s->rmsRadialResidual > options.warnRelativeRms * r) {
    // A start far from the answer usually settles in a poor local minimum about an axis of its
    // own rather than collapsing d_k. Tell that from points that are just not cylindrical: the
    // automatic start's linear circle fits find a much better cylinder.
    const Candidate probe = bestCandidate(set);
    if (std::isfinite(probe.rms) && probe.rms < 0.5 * s->rmsRadialResidual) {
      s->badStart = true;
      reject("bad start: the fit settled in a poor local minimum (RMS radial residual " +
             num(s->rmsRadialResidual) + " mm, " + num(100.0 * s->rmsRadialResidual / r) +
             "% of the radius) while the points fit a cylinder about axis " +
             vecStr(probe.cylinder.axis) + " (" + num(lineAngleDeg(probe.cylinder.axis, a0)) +
             " deg from the initial axis) with RMS " + num(probe.rms) +
             " mm: restart near that axis");
    } else {
      s->warnings.push_back("poor fit: the RMS radial residual " + num(s->rmsRadialResidual) +
                            " mm is " + num(100.0 * s->rmsRadialResidual / r) + "% of the radius");
    }
  }
  s->usable = usable;
}

}  // namespace

Status checkCylinder(const Cylinder& cylinder, const std::string& what) {
  if (!isFinite(cylinder.origin)) return Error{what + ": the origin is not finite"};
  if (!isFinite(cylinder.axis)) return Error{what + ": the axis is not finite"};
  if (!(glm::length(cylinder.axis) > 0.0)) return Error{what + ": the axis is zero"};
  if (!std::isfinite(cylinder.radius)) return Error{what + ": the radius is not finite"};
  if (!(cylinder.radius > 0.0))
    return Error{what + ": the radius " + num(cylinder.radius) + " is not positive"};
  return {};
}

const char* toString(CylinderEnergy energy) {
  return energy == CylinderEnergy::Paper ? "paper" : "normalized";
}

Expected<CylinderEnergy> parseCylinderEnergy(const std::string& name) {
  if (name == "paper") return CylinderEnergy::Paper;
  if (name == "normalized" || name == "normalised") return CylinderEnergy::Normalized;
  return Error{"unknown cylinder energy '" + name + "' (expected paper or normalized)"};
}

bool CylinderFitOptions::validate(std::string* error) const {
  auto bad = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (energy != CylinderEnergy::Paper && energy != CylinderEnergy::Normalized)
    return bad("energy is not Paper or Normalized");
  if (fixedCoordinate != FixedCoordinate::Auto && fixedCoordinate != FixedCoordinate::X &&
      fixedCoordinate != FixedCoordinate::Y && fixedCoordinate != FixedCoordinate::Z)
    return bad("fixedCoordinate is not Auto, X, Y or Z");
  if (minimizer != CylinderMinimizer::LevenbergMarquardt &&
      minimizer != CylinderMinimizer::ConjugateGradient)
    return bad("minimizer is not LevenbergMarquardt or ConjugateGradient");
  if (maxIterations < 1) return bad("maxIterations must be at least 1");
  for (auto [name, v] : {std::pair{"functionTolerance", functionTolerance},
                         std::pair{"gradientTolerance", gradientTolerance},
                         std::pair{"parameterTolerance", parameterTolerance}})
    if (!std::isfinite(v) || v < 0.0) return bad(std::string(name) + " must be finite and >= 0");
  if (numThreads < 1) return bad("numThreads must be at least 1");
  if (!(maxAngleToFixedAxisDeg > 0.0 && maxAngleToFixedAxisDeg < 90.0))
    return bad("maxAngleToFixedAxisDeg must be in (0, 90)");
  if (!(warnAxisTurnDeg > 0.0 && warnAxisTurnDeg <= 90.0))
    return bad("warnAxisTurnDeg must be in (0, 90]");
  if (!(maxRadiusToExtent > 1.0) || !std::isfinite(maxRadiusToExtent))
    return bad("maxRadiusToExtent must be finite and > 1");
  if (!(warnRelativeRms > 0.0) || !std::isfinite(warnRelativeRms))
    return bad("warnRelativeRms must be finite and > 0");
  if (!(warnArcDeg >= 0.0 && warnArcDeg <= 360.0)) return bad("warnArcDeg must be in [0, 360]");
  return true;
}

double cylinderResidual(const glm::dvec3& p, const glm::dvec3& g, const glm::dvec3& d, double r,
                        CylinderEnergy energy, CylinderResidualJacobian* jacobian) {
  const glm::dvec3 u = p - g;  // GP_i
  const glm::dvec3 w = glm::cross(u, d);
  const double ww = glm::dot(w, w), dd = glm::dot(d, d);
  // <w, e_c ^ d> = <e_c, d ^ w> and <w, u ^ e_c> = <e_c, w ^ u>: eqs. 2-6 for all c at once.
  if (energy == CylinderEnergy::Paper) {
    if (jacobian) {
      jacobian->dG = -2.0 * glm::cross(d, w);
      jacobian->dD = 2.0 * glm::cross(w, u) - 2.0 * r * r * d;
      jacobian->dR = -2.0 * r * dd;
    }
    return ww - r * r * dd;
  }
  if (jacobian) {
    jacobian->dG = -2.0 / dd * glm::cross(d, w);
    jacobian->dD = 2.0 / dd * glm::cross(w, u) - 2.0 * ww / (dd * dd) * d;
    jacobian->dR = -2.0 * r;
  }
  return ww / dd - r * r;
}

double cylinderEnergy(const std::vector<glm::dvec3>& points, const glm::dvec3& g,
                      const glm::dvec3& d, double r, CylinderEnergy energy) {
  double e = 0.0;
  for (const glm::dvec3& p : points) {
    const double ri = cylinderResidual(p, g, d, r, energy);
    e += ri * ri;
  }
  return e;
}

CylinderEnergyGradient paperEnergyGradient(const std::vector<glm::dvec3>& points,
                                           const glm::dvec3& g, const glm::dvec3& d, double r) {
  const std::array<glm::dvec3, 3> basis = {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0),
                                           glm::dvec3(0, 0, 1)};  // i, j, k
  const double dd = glm::dot(d, d);
  CylinderEnergyGradient grad;
  for (const glm::dvec3& p : points) {
    const glm::dvec3 gp = p - g;
    const glm::dvec3 w = glm::cross(gp, d);
    const double ri = glm::dot(w, w) - r * r * dd;
    for (int c = 0; c < 3; ++c) {
      grad.dG[c] += -4.0 * ri * glm::dot(w, glm::cross(basis[c], d));  // (2)-(4)
      grad.dD[c] += 4.0 * ri *
                    (glm::dot(w, glm::cross(gp, basis[c])) -  // (5)-(6)
                     r * r * glm::dot(d, basis[c]));
    }
    grad.dR += -4.0 * dd * r * ri;  // (7)
  }
  return grad;
}

Expected<CylinderJacobianCheck> checkCylinderJacobian(const std::vector<glm::dvec3>& points,
                                                      const glm::dvec3& g, const glm::dvec3& d,
                                                      double r, CylinderEnergy energy) {
  if (points.empty()) return Error{"the Jacobian check needs at least one point"};
  for (size_t i = 0; i < points.size(); ++i)
    if (!isFinite(points[i]))
      return Error{"point " + std::to_string(i) + " has a non-finite coordinate"};
  if (!isFinite(g) || !isFinite(d) || !std::isfinite(r) || glm::length(d) == 0.0)
    return Error{"the Jacobian check needs finite parameters and a non-zero axis"};
  const int n = int(points.size());
  CylinderCost analytic(points.data(), n, energy);
  ceres::NumericDiffCostFunction<CylinderResidualFunctor, ceres::RIDDERS, ceres::DYNAMIC, 3, 3, 1>
      numeric(new CylinderResidualFunctor{&points, energy}, ceres::TAKE_OWNERSHIP, n);

  const double gp[3] = {g.x, g.y, g.z}, dp[3] = {d.x, d.y, d.z}, rp[1] = {r};
  const double* params[3] = {gp, dp, rp};
  const std::array<int, 3> sizes = {3, 3, 1};
  std::vector<double> resA(n), resN(n);
  std::array<std::vector<double>, 3> jacA, jacN;
  double* ptrA[3];
  double* ptrN[3];
  for (int b = 0; b < 3; ++b) {
    jacA[b].assign(size_t(n) * sizes[b], 0.0);
    jacN[b].assign(size_t(n) * sizes[b], 0.0);
    ptrA[b] = jacA[b].data();
    ptrN[b] = jacN[b].data();
  }
  if (!analytic.Evaluate(params, resA.data(), ptrA) || !numeric.Evaluate(params, resN.data(), ptrN))
    return Error{"the residuals are not finite at these parameters"};

  CylinderJacobianCheck check;
  check.rows = size_t(n);
  for (int b = 0; b < 3; ++b)
    for (int c = 0; c < sizes[b]; ++c) {
      double columnScale = 0.0;
      for (int i = 0; i < n; ++i)
        columnScale = std::max(columnScale, std::abs(jacN[b][size_t(i) * sizes[b] + c]));
      for (int i = 0; i < n; ++i) {
        const double a = jacA[b][size_t(i) * sizes[b] + c], m = jacN[b][size_t(i) * sizes[b] + c];
        const double err = std::abs(a - m);
        const double floor = std::max(1e-8 * columnScale, std::numeric_limits<double>::min());
        check.maxAbsoluteError = std::max(check.maxAbsoluteError, err);
        check.maxRelativeError =
            std::max(check.maxRelativeError, err / std::max(std::abs(m), floor));
      }
    }
  return check;
}

Expected<Cylinder> estimateInitialCylinder(const std::vector<glm::dvec3>& points) {
  Expected<PointSet> set = analysePoints(points);
  if (!set) return set.error();
  return initialCylinder(*set);
}

Expected<CylinderFitSummary> fitCylinder(const std::vector<glm::dvec3>& points,
                                         const Cylinder& initial,
                                         const CylinderFitOptions& options) {
  std::string why;
  if (!options.validate(&why)) return Error{"cylinder fit options: " + why};
  Expected<PointSet> analysed = analysePoints(points);
  if (!analysed) return analysed.error();
  const PointSet& set = *analysed;
  if (Status st = checkCylinder(initial, "initial cylinder"); !st) return st.error();

  const glm::dvec3 a0 = glm::normalize(initial.axis);
  const int k = chooseFixedCoordinate(a0, options.fixedCoordinate);
  const double toFixed = toDegrees(std::acos(std::min(1.0, std::abs(a0[k]))));
  if (toFixed > options.maxAngleToFixedAxisDeg)
    return Error{"initial cylinder: the axis is " + num(toFixed) + " deg from the " + axisName(k) +
                 " axis whose component is held fixed (at most " +
                 num(options.maxAngleToFixedAxisDeg) + " deg)"};

  // Gauge: slide the start along its axis into the plane x_k = c_k (centred: g_k = 0).
  glm::dvec3 g = initial.origin - set.centroid;
  g -= (g[k] / a0[k]) * a0;
  g[k] = 0.0;
  glm::dvec3 d = a0;
  double r = initial.radius;

  CylinderFitSummary summary;
  summary.energy = options.energy;
  summary.fixedCoordinate = k;
  summary.fixedValue = a0[k];
  summary.pointCount = points.size();
  summary.initial = {g + set.centroid, a0, r};

  // The solver works on centred points scaled to unit extent, so that G, d and r are all of
  // order one (well-conditioned steps, meaningful tolerances). r_i scales with length^2, so
  // E in millimetres is E_scaled * extent^4 for both energies.
  const double scale = 1.0 / set.extent;
  std::vector<glm::dvec3> scaled(set.centered.size());
  for (size_t i = 0; i < scaled.size(); ++i) scaled[i] = set.centered[i] * scale;
  const double energyUnit = std::pow(set.extent, 4);

  double gp[3] = {g.x * scale, g.y * scale, g.z * scale}, dp[3] = {d.x, d.y, d.z},
         rp[1] = {r * scale};
  ceres::Problem problem;
  const int n = int(scaled.size());
  for (int start = 0; start < n; start += kChunk)
    problem.AddResidualBlock(
        new CylinderCost(scaled.data() + start, std::min(kChunk, n - start), options.energy),
        nullptr, gp, dp, rp);
  problem.SetManifold(gp, new ceres::SubsetManifold(3, {k}));
  problem.SetManifold(dp, new ceres::SubsetManifold(3, {k}));

  ceres::Solver::Options solverOptions;
  configureSolver(options, &solverOptions);
  if (std::string err; !solverOptions.IsValid(&err)) return Error{"cylinder fit options: " + err};
  ceres::Solver::Summary ceresSummary;
  ceres::Solve(solverOptions, &problem, &ceresSummary);

  g = glm::dvec3(gp[0], gp[1], gp[2]) / scale;
  d = {dp[0], dp[1], dp[2]};
  r = std::abs(rp[0]) / scale;
  summary.direction = d;
  summary.termination = ceres::TerminationTypeToString(ceresSummary.termination_type);
  summary.message = ceresSummary.message;
  summary.iterations = ceresSummary.num_successful_steps + ceresSummary.num_unsuccessful_steps;
  summary.solveSeconds = ceresSummary.total_time_in_seconds;
  summary.converged = ceresSummary.termination_type == ceres::CONVERGENCE;
  // Ceres' cost is E / 2.
  summary.initialEnergy = 2.0 * ceresSummary.initial_cost * energyUnit;
  summary.finalEnergy = 2.0 * ceresSummary.final_cost * energyUnit;

  if (isFinite(d) && glm::length(d) > 0.0) {
    const glm::dvec3 axis = glm::normalize(d);
    const glm::dvec3 nearest = g - glm::dot(g, axis) * axis;  // centroid is the centred origin
    summary.cylinder = {nearest + set.centroid, axis, r};
    summary.axisTurnDeg = lineAngleDeg(a0, axis);
    radialResiduals(set.centered, nearest, axis, r, &summary);
  } else {
    summary.cylinder = {glm::dvec3(std::numeric_limits<double>::quiet_NaN()), d, r};
  }
  judge(options, set, a0, d, ceresSummary.termination_type, &summary);
  return summary;
}

Expected<CylinderFitSummary> fitCylinder(const std::vector<glm::vec3>& points,
                                         const Cylinder& initial,
                                         const CylinderFitOptions& options) {
  return fitCylinder(toDouble(points), initial, options);
}

Expected<CylinderFitSummary> fitCylinder(const std::vector<glm::dvec3>& points,
                                         const CylinderFitOptions& options) {
  std::string why;
  if (!options.validate(&why)) return Error{"cylinder fit options: " + why};
  Expected<Cylinder> start = estimateInitialCylinder(points);
  if (!start) return start.error();
  return fitCylinder(points, *start, options);
}

Expected<CylinderFitSummary> fitCylinder(const std::vector<glm::vec3>& points,
                                         const CylinderFitOptions& options) {
  return fitCylinder(toDouble(points), options);
}

}  // namespace mimic
