#include "mimic/mask/mask_io.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mimic/util/atomic_file.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string refText() {
  return serializeMask(referenceMask());
}

Error parseError(const Json& j) {
  Expected<WrinkleMask> m = parseMask(j.dump(), "bad.json");
  EXPECT_FALSE(m.ok());
  return m.ok() ? Error{} : m.error();
}

TEST(MaskIo, RoundTripIsExact) {
  const WrinkleMask& a = referenceMask();
  Expected<WrinkleMask> b = parseMask(serializeMask(a), "round trip");
  ASSERT_TRUE(b.ok()) << b.error().message;
  ASSERT_EQ(a.grid.points.size(), b->grid.points.size());
  for (size_t k = 0; k < a.grid.points.size(); ++k) EXPECT_EQ(a.grid.points[k], b->grid.points[k]);
  ASSERT_EQ(a.wrinkles.size(), b->wrinkles.size());
  for (size_t k = 0; k < a.wrinkles.size(); ++k) {
    EXPECT_EQ(a.wrinkles[k].id, b->wrinkles[k].id);
    EXPECT_EQ(a.wrinkles[k].line, b->wrinkles[k].line);
    EXPECT_EQ(a.wrinkles[k].from, b->wrinkles[k].from);
    EXPECT_EQ(a.wrinkles[k].actions, b->wrinkles[k].actions);
    EXPECT_EQ(a.wrinkles[k].emphasis, b->wrinkles[k].emphasis);
  }
  ASSERT_EQ(a.points.size(), b->points.size());
  for (const CharacteristicPoint& p : a.points) EXPECT_EQ(b->findPoint(p.id)->uv, p.uv);
  EXPECT_EQ(serializeMask(*b), serializeMask(a));
}

TEST(MaskIo, ShippedFileMatchesTheEmbeddedMask) {
  Expected<WrinkleMask> m = loadMask(fs::path(MIMIC_SOURCE_DIR) / "data/masks/reference.json");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(serializeMask(*m), refText());
}

TEST(MaskIo, ConvertsCentimetres) {
  Json j = Json::parse(refText());
  for (auto& p : j["grid"]["points"])
    for (auto& c : p) c = c.get<double>() / 10.0;
  for (auto& w : j["wrinkles"]) w["width"] = w["width"].get<double>() / 10.0;
  j["units"] = "cm";
  Expected<WrinkleMask> m = parseMask(j.dump(), "cm.json");
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->grid.points[100].x, referenceMask().grid.points[100].x, 1e-9);
}

TEST(MaskIo, ReportsProblemsWithTheirJsonPath) {
  const Json good = Json::parse(refText());
  Json j = good;
  j["wrinkles"][3]["line"] = "seven";
  EXPECT_NE(parseError(j).message.find("bad.json: /wrinkles/3/line: must be an integer"),
            std::string::npos);
  j = good;
  j["grid"]["points"][5] = {1.0, 2.0};
  EXPECT_NE(parseError(j).message.find("/grid/points/5"), std::string::npos);
  j = good;
  j["grid"]["points"].erase(0);
  EXPECT_NE(parseError(j).message.find("nu*nv"), std::string::npos);
  j = good;
  j["wrinkles"][0]["axis"] = "w";
  j["wrinkles"][1]["kind"] = "wavy";
  const Error both = parseError(j);  // every problem is reported, not just the first
  EXPECT_NE(both.message.find("/wrinkles/0/axis"), std::string::npos);
  EXPECT_NE(both.message.find("/wrinkles/1/kind"), std::string::npos);
  j = good;
  j["points"]["nose_tip"] = {1.0, "x"};
  EXPECT_NE(parseError(j).message.find("/points/nose_tip/1"), std::string::npos);
  j = good;
  j["units"] = "inch";
  EXPECT_NE(parseError(j).message.find("/units"), std::string::npos);
  j = good;
  j["wrinkles"][0]["to"] = 999;
  EXPECT_NE(parseError(j).message.find("forehead_1"), std::string::npos);
}

TEST(MaskIo, RefusesOtherFormatsAndVersions) {
  Json j = Json::parse(refText());
  j["version"] = 2;
  EXPECT_NE(parseError(j).message.find("version 2 is not supported"), std::string::npos);
  j["format"] = "something-else";
  j["version"] = 1;
  EXPECT_NE(parseError(j).message.find("not a Mimic wrinkle mask"), std::string::npos);
  EXPECT_NE(parseError(Json::array()).message.find("top level"), std::string::npos);
  Expected<WrinkleMask> m = parseMask("{\"format\": \n  oops", "broken.json");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("broken.json:2:"), std::string::npos) << m.error().message;
  EXPECT_FALSE(parseMask("", "empty.json").ok());
  // A number too large for a double is an error, not an exception (found by the fuzzer).
  Expected<WrinkleMask> huge = parseMask("{\"version\": 1111e1111111111122222222}", "huge.json");
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error().message.find("huge.json"), std::string::npos);
}

TEST(MaskIo, LoadErrorsNameTheFile) {
  Expected<WrinkleMask> m = loadMask("/nonexistent/dir/mask.json");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("/nonexistent/dir/mask.json"), std::string::npos);
}

TEST(MaskIo, SaveIsAtomicAndLeavesNoTemporaryFiles) {
  const fs::path dir = fs::temp_directory_path() / "mimic_mask_io_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "mask.json";
  ASSERT_TRUE(saveMask(target, referenceMask()).ok());
  const std::string before = *readFile(target);
  // A mask that fails validation must not replace the good file.
  WrinkleMask bad = referenceMask();
  bad.wrinkles[0].line = -4;
  EXPECT_FALSE(saveMask(target, bad).ok());
  EXPECT_EQ(*readFile(target), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  EXPECT_FALSE(saveMask(dir / "missing_dir" / "m.json", referenceMask()).ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mimic

namespace mimic {
namespace {

Json refJson() {
  return Json::parse(serializeMask(referenceMask()));
}

TEST(MaskIoActions, ActionsSkinAndExpressionsRoundTrip) {
  const WrinkleMask& a = referenceMask();
  ASSERT_EQ(a.actions.size(), 28u);
  Expected<WrinkleMask> b = parseMask(serializeMask(a), "round trip");
  ASSERT_TRUE(b.ok()) << b.error().message;
  ASSERT_EQ(b->actions.size(), a.actions.size());
  for (size_t k = 0; k < a.actions.size(); ++k) {
    EXPECT_EQ(b->actions[k].id, a.actions[k].id);
    ASSERT_EQ(b->actions[k].fields.size(), a.actions[k].fields.size());
    const ForceField &fa = a.actions[k].fields[0], &fb = b->actions[k].fields[0];
    EXPECT_EQ(fa.type, fb.type);
    EXPECT_EQ(fa.origin, fb.origin);
    EXPECT_EQ(fa.zone.radii, fb.zone.radii);
    EXPECT_EQ(fa.strength, fb.strength);
  }
  EXPECT_EQ(b->skin.size(), a.skin.size());
  EXPECT_EQ(b->expressions.size(), 7u);
}

TEST(MaskIoActions, BadActionsAreReportedWithTheirPath) {
  Json j = refJson();
  j["actions"][3]["fields"][0]["type"] = "twist";
  EXPECT_NE(parseError(j).message.find("/actions/3/fields/0/type"), std::string::npos);
  j = refJson();
  j["actions"][0]["fields"][0].erase("origin");
  EXPECT_NE(parseError(j).message.find("/actions/0/fields/0/origin"), std::string::npos);
  j = refJson();
  j["actions"][2]["fields"][0]["zone"]["radii"] = {0.0, 1.0};
  EXPECT_NE(parseError(j).message.find("zone radii"), std::string::npos);
  j = refJson();
  j["actions"][5]["fields"][0]["strength"] = -4;
  EXPECT_NE(parseError(j).message.find("strength"), std::string::npos);
  j = refJson();
  j["actions"][1]["id"] = j["actions"][0]["id"];
  EXPECT_NE(parseError(j).message.find("used twice"), std::string::npos);
  j = refJson();
  j["expressions"]["surprise"]["jaw_wiggle"] = 1.0;
  EXPECT_NE(parseError(j).message.find("jaw_wiggle"), std::string::npos);
  j = refJson();
  j["expressions"]["surprise"]["jaw_open"] = 7.0;
  EXPECT_NE(parseError(j).message.find("[0, 2]"), std::string::npos);
  j = refJson();
  j["wrinkles"][0]["actions"] = {"frontalis_typo"};
  EXPECT_NE(parseError(j).message.find("frontalis_typo"), std::string::npos);
  j = refJson();
  j["skin"][0]["stiffness"] = 0.0;
  EXPECT_NE(parseError(j).message.find("stiffness"), std::string::npos);
}

TEST(MaskIoActions, AMaskWithoutActionsStillLoads) {
  Json j = refJson();
  j.erase("actions");
  j.erase("expressions");
  for (Json& w : j["wrinkles"]) w["actions"] = Json::array({"anything"});
  Expected<WrinkleMask> m = parseMask(j.dump(), "old.json");
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_TRUE(m->actions.empty());
}

}  // namespace
}  // namespace mimic
