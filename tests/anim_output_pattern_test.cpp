// Tests of OutputPattern (anim/output_pattern.h): '#' runs, zero padding, formats by
// extension, and the patterns it must refuse.

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mimic/anim/output_pattern.h"

namespace mimic {
namespace {

using ::testing::HasSubstr;

OutputPattern parse(const std::string& text) {
  Expected<OutputPattern> p = parseOutputPattern(text);
  EXPECT_TRUE(p.ok()) << (p ? "" : p.error().message);
  return p ? *p : OutputPattern{};
}

std::string refusal(const std::string& text) {
  Expected<OutputPattern> p = parseOutputPattern(text);
  EXPECT_FALSE(p.ok()) << text << " was accepted";
  return p ? "" : p.error().message;
}

TEST(OutputPattern, RunLengthSetsZeroPadding) {
  const OutputPattern p = parse("out/face_####.png");
  EXPECT_EQ(p.format, ImageFormat::Png);
  EXPECT_EQ(p.frameRuns, 1);
  EXPECT_EQ(p.minWidth, 4);
  EXPECT_EQ(p.path(7), "out/face_0007.png");
  EXPECT_EQ(p.path(120), "out/face_0120.png");
  EXPECT_EQ(p.path(0), "out/face_0000.png");
  EXPECT_EQ(parse("f_#.png").path(7), "f_7.png");
  EXPECT_EQ(parse("f_##.png").path(7), "f_07.png");
  EXPECT_EQ(parse("f_######.exr").path(42), "f_000042.exr");
}

TEST(OutputPattern, WideNumbersAreWrittenInFull) {
  const OutputPattern p = parse("f_##.png");
  EXPECT_EQ(p.path(123), "f_123.png");
  EXPECT_EQ(p.path(10000000), "f_10000000.png");
  // Distinct frames still get distinct, ordered-by-width names.
  EXPECT_NE(p.path(99), p.path(100));
}

TEST(OutputPattern, NegativeFramesKeepTheirSignInsideTheWidth) {
  const OutputPattern p = parse("f_####.png");
  EXPECT_EQ(p.path(-7), "f_-007.png");
  EXPECT_EQ(p.path(-1234), "f_-1234.png");
  EXPECT_NE(p.path(-7), p.path(7));
}

// A run wider than any number (the fuzzer's find: a fixed 48-byte buffer cut it short, and
// every frame got the same file, each render overwriting the last).
TEST(OutputPattern, AnyRunWidthPadsInFullAndKeepsFramesApart) {
  const std::string hashes(92, '#');
  Expected<OutputPattern> p = parseOutputPattern("r" + hashes + ".exr");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->path(7).string(), "r" + std::string(91, '0') + "7.exr");
  EXPECT_EQ(p->path(-7).string(), "r-" + std::string(90, '0') + "7.exr");
  EXPECT_EQ(p->path(-2147483647 - 1).string(), "r-" + std::string(81, '0') + "2147483648.exr");
  EXPECT_NE(p->path(1), p->path(2));
}

TEST(OutputPattern, EveryRunIsReplaced) {
  const OutputPattern p = parse("out/###/shot_#####.exr");
  EXPECT_EQ(p.frameRuns, 2);
  EXPECT_EQ(p.minWidth, 3);
  EXPECT_EQ(p.path(5), "out/005/shot_00005.exr");
  EXPECT_EQ(parse("####.png").path(3), "0003.png");
}

TEST(OutputPattern, FormatFromExtensionCaseInsensitive) {
  EXPECT_EQ(parse("a_#.PNG").format, ImageFormat::Png);
  EXPECT_EQ(parse("a_#.Exr").format, ImageFormat::Exr);
  EXPECT_EQ(parse("dir.v2/a_#.exr").format, ImageFormat::Exr);
  EXPECT_STREQ(toString(ImageFormat::Png), "png");
  EXPECT_STREQ(toString(ImageFormat::Exr), "exr");
}

TEST(OutputPattern, RefusesWhatIsNotAnImageFile) {
  EXPECT_THAT(refusal(""), HasSubstr("is empty"));
  EXPECT_THAT(refusal("out/"), HasSubstr("directory"));
  EXPECT_THAT(refusal("out/.."), HasSubstr("directory"));
  EXPECT_THAT(refusal("out/face_####"), HasSubstr(".png or .exr"));
  EXPECT_THAT(refusal("out/.png"), HasSubstr(".png or .exr"));
  EXPECT_THAT(refusal("out/face_####.jpg"), HasSubstr("unknown image format '.jpg'"));
  EXPECT_THAT(refusal("out/face.####"), HasSubstr("'#' in the extension"));
  EXPECT_THAT(refusal("face_#.tiff"), HasSubstr("'face_#.tiff'"));  // names the pattern
}

TEST(OutputPattern, FixedNameOnlyForOneFrame) {
  const OutputPattern p = parse("still.png");
  EXPECT_EQ(p.frameRuns, 0);
  EXPECT_EQ(p.path(40), "still.png");
  EXPECT_TRUE(p.checkFrames({40}).ok());
  EXPECT_TRUE(p.checkFrames({40, 40}).ok());  // the same frame twice is still one file
  const Status several = p.checkFrames({1, 2, 3});
  ASSERT_FALSE(several.ok());
  EXPECT_THAT(several.error().message, HasSubstr("no '#'"));
  EXPECT_THAT(several.error().message, HasSubstr("3 frames"));
  EXPECT_THAT(several.error().message, HasSubstr("face_####.png"));
  EXPECT_TRUE(parse("f_#.png").checkFrames({1, 2, 3}).ok());
}

}  // namespace
}  // namespace mimic
