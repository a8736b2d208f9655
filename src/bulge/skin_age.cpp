#include "mimic/bulge/skin_age.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace mimic {

bool SkinAgeParameters::validate(std::string* error) const {
  auto failWith = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!std::isfinite(age0) || !std::isfinite(ageMax) || !std::isfinite(dilMax))
    return failWith("skin age parameters must be finite");
  if (ageMax <= age0) return failWith("skin age parameter ageMax must be > age0");
  if (dilMax < 0.0) return failWith("skin age parameter dilMax must be >= 0");
  return true;
}

double dilatationFactor(const SkinAgeParameters& params, double age, double emphasis) {
  assert(params.validate(nullptr));
  assert(std::isfinite(age) && std::isfinite(emphasis) && emphasis >= 0.0);
  const double slope = params.dilMax / (params.ageMax - params.age0);
  return std::max(1.0, 1.0 + emphasis * (age - params.age0) * slope);
}

Expected<double> dilatedLength(double dInit, double age, const SkinAgeParameters& params,
                               double emphasis) {
  std::string error;
  if (!params.validate(&error)) return Error{error};
  if (!std::isfinite(dInit) || dInit <= 0.0)
    return Error{"d_init must be finite and > 0, got " + std::to_string(dInit)};
  if (!std::isfinite(age) || age < 0.0)
    return Error{"age must be finite and >= 0, got " + std::to_string(age)};
  if (!std::isfinite(emphasis) || emphasis < 0.0)
    return Error{"emphasis must be finite and >= 0, got " + std::to_string(emphasis)};
  return dInit * dilatationFactor(params, age, emphasis);
}

}  // namespace mimic
