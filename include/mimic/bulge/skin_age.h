#pragma once
// Skin dilatation with age (Viaud & Yahia 1992, §5, eq. 10) and the per-wrinkle emphasis of §5.2.
//
// The skin starts to dilate at age AGE0 and dilates linearly, reaching 1 + DIL_MAX at AGE_MAX:
//   d_real = d_init · max(1, 1 + e · (t − AGE0) · DIL_MAX / (AGE_MAX − AGE0))
// where t is the face's age in years and e >= 0 the wrinkle's emphasis coefficient (e = 1 is
// the paper's formula, e = 0 removes the dilatation, e = 2 doubles it). Past AGE_MAX the
// formula keeps its slope, as in the paper. The result is the arc length solveBulge() targets.

#include <string>

#include "mimic/util/expected.h"

namespace mimic {

struct SkinAgeParameters {
  double age0 = 35.0;    // AGE0, years: dilatation starts here (the paper's "35 years old approx.")
  double ageMax = 90.0;  // AGE_MAX, years: > age0
  double dilMax = 0.15;  // DIL_MAX: relative dilatation reached at ageMax, >= 0

  // False (message names the field) for non-finite values, ageMax <= age0 or dilMax < 0.
  bool validate(std::string* error) const;
};

// The factor max(1, 1 + e·(t − AGE0)·DIL_MAX/(AGE_MAX − AGE0)). Asserts valid parameters,
// a finite age and a finite emphasis >= 0.
double dilatationFactor(const SkinAgeParameters& params, double age, double emphasis = 1.0);

// d_real for a wrinkle of rest length dInit at `age`. Errors name the bad value: parameters,
// dInit not finite or <= 0, age not finite or < 0, emphasis not finite or < 0.
Expected<double> dilatedLength(double dInit, double age, const SkinAgeParameters& params,
                               double emphasis = 1.0);

}  // namespace mimic
