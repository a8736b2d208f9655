// `mimic bulge length` and `mimic bulge solve`, run as a user would (MIMIC_BINARY via popen):
// JSON and text output checked against the library, error and usage exit codes.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_helpers.h"
#include "mimic/bulge/segment.h"

namespace mimic {
namespace {

using testing_cli::CliRun;
using testing_cli::runMimic;

TEST(BulgeCli, LengthJsonMatchesTheLibrary) {
  const CliRun r = runMimic("bulge length --d 10 --a 5 --alpha 0.7 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double exact = bulgeArcLength(10.0, 5.0, 0.7);
  EXPECT_NEAR(j["adaptive"]["length"].get<double>(), exact, 1e-10 * exact);
  EXPECT_NEAR(j["gauss16"].get<double>(), exact, 1e-6 * exact);
  EXPECT_NEAR(j["table"]["length"].get<double>(), exact, 0.01 * exact);
  EXPECT_EQ(j["table"]["grid"], nlohmann::json({21, 11, 21}));
  EXPECT_EQ(j["table"]["scale"].get<double>(), 1.0);
}

TEST(BulgeCli, LengthTextAndAsymmetricFamily) {
  const CliRun text = runMimic("bulge length --d 3 --a 0 --alpha 1");
  ASSERT_EQ(text.code, 0) << text.out;
  EXPECT_NE(text.out.find("adaptive  3 "), std::string::npos) << text.out;  // a = 0: the chord
  EXPECT_NE(text.out.find("21x11x21"), std::string::npos);
  const CliRun fold =
      runMimic("bulge length --d 10 --a 8 --alpha 1.3 --lambda 1.5 --mu 0.5 --json");
  ASSERT_EQ(fold.code, 0) << fold.out;
  const nlohmann::json j = nlohmann::json::parse(fold.out);
  const double exact =
      bulgeArcLengthAdaptive({10.0, 8.0, 1.3, BulgeAsymmetry::nasolabial()}).length;
  EXPECT_NEAR(j["adaptive"]["length"].get<double>(), exact, 1e-10 * exact);
  EXPECT_GT(std::abs(exact - bulgeArcLength(10.0, 8.0, 1.3)), 0.1);
}

TEST(BulgeCli, SolveJsonReachesTheTarget) {
  const CliRun r = runMimic("bulge solve --d 10 --dreal 11 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["branch"], "angle");
  EXPECT_EQ(j["a"].get<double>(), 10.0);  // --a defaults to d
  const double a = j["a"].get<double>(), alpha = j["alpha"].get<double>();
  EXPECT_NEAR(bulgeArcLength(10.0, a, alpha), 11.0, 1e-4);
  EXPECT_NEAR(j["length"].get<double>(), 11.0, 1e-4);
  // The amplitude branch, with an explicit --a.
  const CliRun amp = runMimic("bulge solve --d 10 --dreal 14 --a 2 --json");
  ASSERT_EQ(amp.code, 0) << amp.out;
  const nlohmann::json k = nlohmann::json::parse(amp.out);
  EXPECT_EQ(k["branch"], "amplitude");
  EXPECT_NEAR(k["alpha"].get<double>(), std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(bulgeArcLength(10.0, k["a"].get<double>(), k["alpha"].get<double>()), 14.0, 1e-4);
}

TEST(BulgeCli, SolveTextFlatAndAgeDilatation) {
  const CliRun flat = runMimic("bulge solve --d 5 --dreal 4");
  ASSERT_EQ(flat.code, 0) << flat.out;
  EXPECT_NE(flat.out.find("status flat"), std::string::npos) << flat.out;
  EXPECT_NE(flat.out.find("a = 0 "), std::string::npos) << flat.out;
  // d_real from eq. 10: 10 mm at 90 with the defaults (35, 90, 0.15) is 11.5 mm.
  const CliRun aged = runMimic("bulge solve --d 10 --dinit 10 --age 90 --json");
  ASSERT_EQ(aged.code, 0) << aged.out;
  const nlohmann::json j = nlohmann::json::parse(aged.out);
  EXPECT_NEAR(j["d_real"].get<double>(), 11.5, 1e-12);
  const CliRun young = runMimic("bulge solve --d 10 --dinit 10 --age 30 --json");
  ASSERT_EQ(young.code, 0) << young.out;
  EXPECT_EQ(nlohmann::json::parse(young.out)["status"], "flat");
}

TEST(BulgeCli, BadValuesExitOneUsageErrorsExitTwo) {
  const CliRun negative = runMimic("bulge length --d -1 --a 1 --alpha 0.5");
  EXPECT_EQ(negative.code, 1) << negative.out;
  EXPECT_NE(negative.out.find("mimic bulge length: d must be"), std::string::npos) << negative.out;
  const CliRun nan = runMimic("bulge solve --d nan --dreal 2");
  EXPECT_EQ(nan.code, 1) << nan.out;
  EXPECT_NE(nan.out.find("d is not finite"), std::string::npos) << nan.out;
  const CliRun wide = runMimic("bulge solve --d 1 --dreal 2 --alpha-max 4");
  EXPECT_EQ(wide.code, 1) << wide.out;
  const CliRun badAge = runMimic("bulge solve --d 1 --dinit 1 --age 50 --age-max 20");
  EXPECT_EQ(badAge.code, 1) << badAge.out;
  EXPECT_NE(badAge.out.find("ageMax"), std::string::npos) << badAge.out;
  EXPECT_EQ(runMimic("bulge solve --d 1").code, 2);         // neither --dreal nor --dinit/--age
  EXPECT_EQ(runMimic("bulge length --d 1 --a 1").code, 2);  // missing --alpha
  EXPECT_EQ(runMimic("bulge").code, 2);
  EXPECT_EQ(runMimic("bulge solve --d 1 --dreal 2 --dinit 1").code, 2);
}

}  // namespace
}  // namespace mimic
