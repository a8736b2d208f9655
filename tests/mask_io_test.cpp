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
