// Eq. 10: no dilatation before AGE0, linear after, DIL_MAX reached at AGE_MAX, and the
// per-wrinkle emphasis that scales it.
#include "mimic/bulge/skin_age.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mimic {
namespace {

TEST(SkinAge, NoDilatationBeforeAge0) {
  const SkinAgeParameters p;  // 35, 90, 0.15
  for (double age : {0.0, 10.0, 34.9, 35.0}) {
    EXPECT_EQ(dilatationFactor(p, age), 1.0) << age;
    EXPECT_EQ(dilatedLength(12.0, age, p).value(), 12.0) << age;
  }
}

TEST(SkinAge, LinearFromAge0ReachingDilMaxAtAgeMax) {
  SkinAgeParameters p;
  p.age0 = 30.0;
  p.ageMax = 80.0;
  p.dilMax = 0.2;
  EXPECT_NEAR(dilatationFactor(p, 80.0), 1.2, 1e-15);
  EXPECT_NEAR(dilatationFactor(p, 55.0), 1.1, 1e-15);
  // Equal steps in age give equal steps in length, and the paper's formula keeps its slope
  // past AGE_MAX.
  const double step = dilatationFactor(p, 41.0) - dilatationFactor(p, 40.0);
  EXPECT_NEAR(step, 0.2 / 50.0, 1e-15);
  EXPECT_NEAR(dilatationFactor(p, 71.0) - dilatationFactor(p, 70.0), step, 1e-14);
  EXPECT_NEAR(dilatationFactor(p, 90.0), 1.24, 1e-14);
  EXPECT_NEAR(dilatedLength(10.0, 55.0, p).value(), 11.0, 1e-13);
}

TEST(SkinAge, EmphasisScalesTheDilatation) {
  const SkinAgeParameters p;
  const double base = dilatationFactor(p, 70.0) - 1.0;
  EXPECT_GT(base, 0.0);
  EXPECT_EQ(dilatationFactor(p, 70.0, 0.0), 1.0);  // emphasis 0: no dilatation at any age
  EXPECT_EQ(dilatedLength(7.0, 88.0, p, 0.0).value(), 7.0);
  EXPECT_NEAR(dilatationFactor(p, 70.0, 2.0) - 1.0, 2.0 * base, 1e-15);
  EXPECT_NEAR(dilatationFactor(p, 70.0, 0.5) - 1.0, 0.5 * base, 1e-15);
  EXPECT_EQ(dilatationFactor(p, 20.0, 3.0), 1.0);  // still nothing before AGE0
  SkinAgeParameters none = p;
  none.dilMax = 0.0;
  EXPECT_EQ(dilatationFactor(none, 80.0, 5.0), 1.0);
}

TEST(SkinAge, BadParametersAndInputsAreErrors) {
  std::string error;
  SkinAgeParameters p;
  EXPECT_TRUE(p.validate(&error));
  p.ageMax = 35.0;
  EXPECT_FALSE(p.validate(&error));
  EXPECT_NE(error.find("ageMax"), std::string::npos);
  p = {};
  p.dilMax = -0.1;
  EXPECT_FALSE(p.validate(&error));
  EXPECT_NE(error.find("dilMax"), std::string::npos);
  p = {};
  p.age0 = std::nan("");
  EXPECT_FALSE(p.validate(&error));
  EXPECT_NE(error.find("finite"), std::string::npos);
  p = {};
  p.ageMax = INFINITY;
  EXPECT_FALSE(p.validate(&error));

  const SkinAgeParameters ok;
  SkinAgeParameters bad;
  bad.dilMax = -1.0;
  EXPECT_NE(dilatedLength(1.0, 50.0, bad).error().message.find("dilMax"), std::string::npos);
  EXPECT_NE(dilatedLength(0.0, 50.0, ok).error().message.find("d_init"), std::string::npos);
  EXPECT_NE(dilatedLength(std::nan(""), 50.0, ok).error().message.find("d_init"),
            std::string::npos);
  EXPECT_NE(dilatedLength(1.0, -3.0, ok).error().message.find("age"), std::string::npos);
  EXPECT_NE(dilatedLength(1.0, INFINITY, ok).error().message.find("age"), std::string::npos);
  EXPECT_NE(dilatedLength(1.0, 50.0, ok, -1.0).error().message.find("emphasis"), std::string::npos);
  EXPECT_NE(dilatedLength(1.0, 50.0, ok, std::nan("")).error().message.find("emphasis"),
            std::string::npos);
}

}  // namespace
}  // namespace mimic
