// Landmark files: parsing, units, id checks with suggestions, degeneracy, round trip.
#include <gtest/gtest.h>

#include <string>

#include "mimic/mask/mask_io.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/transfer/landmarks.h"

namespace mimic {
namespace {

// Landmarks taken from the reference mask itself: a realistic, non-degenerate configuration.
Landmarks referenceLandmarks() {
  Landmarks lm;
  lm.source = "ref";
  const WrinkleMask& mask = referenceMask();
  for (const std::string& id : requiredPointIds()) {
    lm.ids.push_back(id);
    lm.positions.push_back(pointPosition(mask, *mask.findPoint(id)));
  }
  return lm;
}

std::string essentialJson(const std::string& units, const std::string& extra = "") {
  // A flat but two-dimensional arrangement (all in z = 0).
  return "{\"units\": " + units +
         ", \"landmarks\": {"
         "\"eye_outer_l\": [45, 0, 0], \"eye_inner_l\": [15, 0, 0], \"eye_inner_r\": [-15, 0, 0],"
         "\"eye_outer_r\": [-45, 0, 0], \"nose_tip\": [0, -35, 20],"
         "\"mouth_corner_l\": [25, -65, 0], \"mouth_corner_r\": [-25, -65, 0],"
         "\"chin\": [0, -110, 0], \"forehead_top\": [0, 70, 0]" +
         extra + "}}";
}

TEST(TransferLandmarks, ParsesEssentialIdsInMillimetres) {
  Expected<Landmarks> lm = parseLandmarks(essentialJson("\"mm\""), "a.json");
  ASSERT_TRUE(lm.ok()) << lm.error().message;
  EXPECT_EQ(lm->size(), essentialLandmarkIds().size());
  ASSERT_NE(lm->find("nose_tip"), nullptr);
  EXPECT_EQ(*lm->find("nose_tip"), glm::dvec3(0, -35, 20));
  EXPECT_EQ(lm->find("nasion"), nullptr);
  // Kept in requiredPointIds() order, whatever the file's order.
  EXPECT_EQ(lm->ids.front(), "eye_outer_l");
}

TEST(TransferLandmarks, ConvertsUnits) {
  for (const auto& [units, scale] : std::vector<std::pair<std::string, double>>{
           {"\"cm\"", 10.0}, {"\"m\"", 1000.0}, {"2.5", 2.5}}) {
    Expected<Landmarks> lm = parseLandmarks(essentialJson(units), "a.json");
    ASSERT_TRUE(lm.ok()) << lm.error().message;
    EXPECT_DOUBLE_EQ(lm->find("chin")->y, -110.0 * scale) << units;
  }
  Expected<Landmarks> bad = parseLandmarks(essentialJson("\"inch\""), "a.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("a.json: /units:"), std::string::npos);
  EXPECT_FALSE(parseLandmarks(essentialJson("-1"), "a.json").ok());
}

TEST(TransferLandmarks, UnknownIdIsNamedWithSuggestion) {
  Expected<Landmarks> lm = parseLandmarks(essentialJson("\"mm\"", ", \"nose_tipp\": [0,0,0]"), "a");
  ASSERT_FALSE(lm.ok());
  EXPECT_NE(lm.error().message.find("/landmarks/nose_tipp"), std::string::npos)
      << lm.error().message;
  EXPECT_NE(lm.error().message.find("did you mean \"nose_tip\""), std::string::npos);
}

TEST(TransferLandmarks, MissingEssentialIdsAreListed) {
  const std::string text =
      "{\"landmarks\": {\"eye_outer_l\": [45, 0, 0], \"eye_inner_l\": [15, 0, 0],"
      "\"eye_inner_r\": [-15, 0, 0], \"eye_outer_r\": [-45, 0, 0], \"nose_tip\": [0, -35, 20],"
      "\"mouth_corner_l\": [25, -65, 0], \"mouth_corner_r\": [-25, -65, 0]}}";
  Expected<Landmarks> lm = parseLandmarks(text, "a");
  ASSERT_FALSE(lm.ok());
  EXPECT_NE(lm.error().message.find("missing required landmarks: chin, forehead_top"),
            std::string::npos)
      << lm.error().message;
}

TEST(TransferLandmarks, BadValuesGiveJsonPaths) {
  Expected<Landmarks> lm =
      parseLandmarks(essentialJson("\"mm\"", ", \"nasion\": [0, 1]"), "a.json");
  ASSERT_FALSE(lm.ok());
  EXPECT_NE(lm.error().message.find("a.json: /landmarks/nasion: must be an array of 3"),
            std::string::npos)
      << lm.error().message;
  EXPECT_FALSE(parseLandmarks("{\"landmarks\": [1]}", "a").ok());
  EXPECT_FALSE(parseLandmarks("[]", "a").ok());
  Expected<Landmarks> syntax = parseLandmarks("{\"landmarks\": {", "a.json");
  ASSERT_FALSE(syntax.ok());
  EXPECT_NE(syntax.error().message.find("a.json:1:"), std::string::npos);
  // Overflows once scaled to millimetres.
  EXPECT_FALSE(parseLandmarks(essentialJson("1e300", ", \"nasion\": [1e300, 0, 0]"), "a").ok());
}

TEST(TransferLandmarks, DegenerateConfigurationsAreErrors) {
  Landmarks lm = referenceLandmarks();
  EXPECT_TRUE(checkLandmarks(lm).ok());

  Landmarks coincident = lm;
  coincident.positions[1] = coincident.positions[0];
  Status s = checkLandmarks(coincident);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("eye_outer_l and eye_inner_l coincide"), std::string::npos)
      << s.error().message;

  Landmarks line = lm;
  for (size_t i = 0; i < line.positions.size(); ++i)
    line.positions[i] = glm::dvec3(10.0 * double(i), 0.5 * double(i % 2), 0.0);
  s = checkLandmarks(line);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("nearly on one line"), std::string::npos);

  Landmarks same = lm;
  for (glm::dvec3& p : same.positions) p = glm::dvec3(3.0);
  EXPECT_FALSE(checkLandmarks(same).ok());
}

TEST(TransferLandmarks, SerializeRoundTripsExactly) {
  const Landmarks lm = referenceLandmarks();
  Expected<Landmarks> back = parseLandmarks(serializeLandmarks(lm), "rt.json");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->ids, lm.ids);
  EXPECT_EQ(back->positions, lm.positions);
}

TEST(TransferLandmarks, EditDistance) {
  EXPECT_EQ(editDistance("", "abc"), 3u);
  EXPECT_EQ(editDistance("chin", "chin"), 0u);
  EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
}

TEST(TransferLandmarks, LoadReportsMissingFile) {
  Expected<Landmarks> lm = loadLandmarks("/nonexistent/landmarks.json");
  ASSERT_FALSE(lm.ok());
  EXPECT_NE(lm.error().message.find("/nonexistent/landmarks.json"), std::string::npos);
}

}  // namespace
}  // namespace mimic
