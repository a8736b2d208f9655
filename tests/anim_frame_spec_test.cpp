// Frame specs: every form of the grammar, the order and duplicate rule, negative frames, the
// limits, and an error naming the bad item for every malformed spec.
#include "mimic/anim/frame_spec.h"

#include <numeric>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mimic {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::vector<int> parsed(const std::string& spec) {
  auto r = parseFrameSpec(spec);
  EXPECT_TRUE(r.ok()) << spec << ": " << (r.ok() ? "" : r.error().message);
  return r.ok() ? *r : std::vector<int>{};
}

std::string errorOf(const std::string& spec) {
  auto r = parseFrameSpec(spec);
  EXPECT_FALSE(r.ok()) << spec << " parsed";
  return r.ok() ? std::string() : r.error().message;
}

std::vector<int> iota(int first, int last) {
  std::vector<int> v(size_t(last - first + 1));
  std::iota(v.begin(), v.end(), first);
  return v;
}

TEST(FrameSpec, SingleFrame) {
  EXPECT_THAT(parsed("7"), ElementsAre(7));
  EXPECT_THAT(parsed("0"), ElementsAre(0));
}

TEST(FrameSpec, RangeIncludesBothEnds) {
  EXPECT_EQ(parsed("1-120"), iota(1, 120));
  EXPECT_THAT(parsed("5-5"), ElementsAre(5));
}

TEST(FrameSpec, StepStartsAtFirstAndStopsAtOrBeforeLast) {
  std::vector<int> odd;
  for (int f = 1; f <= 119; f += 2) odd.push_back(f);
  EXPECT_EQ(parsed("1-120x2"), odd);
  EXPECT_THAT(parsed("1-10x4"), ElementsAre(1, 5, 9));
  EXPECT_THAT(parsed("1-10x3"), ElementsAre(1, 4, 7, 10));
  EXPECT_THAT(parsed("3-4x100"), ElementsAre(3));
  EXPECT_EQ(parsed("1-10x1"), iota(1, 10));
}

TEST(FrameSpec, ListAndMixes) {
  EXPECT_THAT(parsed("5,8,10-12"), ElementsAre(5, 8, 10, 11, 12));
  EXPECT_THAT(parsed("1-10x3,20,30-32"), ElementsAre(1, 4, 7, 10, 20, 30, 31, 32));
}

TEST(FrameSpec, KeepsListedOrder) {
  EXPECT_THAT(parsed("100,1-3"), ElementsAre(100, 1, 2, 3));
  EXPECT_THAT(parsed("9,3,5"), ElementsAre(9, 3, 5));
}

TEST(FrameSpec, DropsLaterDuplicates) {
  EXPECT_THAT(parsed("1-5,3"), ElementsAre(1, 2, 3, 4, 5));
  EXPECT_THAT(parsed("4,1-5"), ElementsAre(4, 1, 2, 3, 5));
  EXPECT_THAT(parsed("2,2,2"), ElementsAre(2));
  EXPECT_THAT(parsed("1-9x2,1-9x3"), ElementsAre(1, 3, 5, 7, 9, 4));
}

TEST(FrameSpec, NegativeFrames) {
  EXPECT_THAT(parsed("-3"), ElementsAre(-3));
  EXPECT_THAT(parsed("-3-2"), ElementsAre(-3, -2, -1, 0, 1, 2));
  EXPECT_THAT(parsed("-10--8"), ElementsAre(-10, -9, -8));
  EXPECT_THAT(parsed("-10--1x4"), ElementsAre(-10, -6, -2));
}

TEST(FrameSpec, WhitespaceAroundItems) {
  EXPECT_THAT(parsed(" 1-3 , 7\t"), ElementsAre(1, 2, 3, 7));
}

TEST(FrameSpec, LimitsAreInclusive) {
  EXPECT_THAT(parsed(std::to_string(kMaxFrameSpecFrame)), ElementsAre(kMaxFrameSpecFrame));
  EXPECT_THAT(parsed(std::to_string(-kMaxFrameSpecFrame)), ElementsAre(-kMaxFrameSpecFrame));
  EXPECT_EQ(parsed("1-" + std::to_string(kMaxFrameSpecCount)).size(), size_t(kMaxFrameSpecCount));
  // A step brings a wide range under the count limit.
  EXPECT_EQ(parsed("0-9999999x10").size(), 1000000u);
}

TEST(FrameSpec, EmptySpec) {
  EXPECT_THAT(errorOf(""), HasSubstr("is empty"));
  EXPECT_THAT(errorOf("  "), HasSubstr("is empty"));
}

TEST(FrameSpec, EmptyItemsNameTheirPosition) {
  EXPECT_THAT(errorOf("1,,2"), HasSubstr("item 2 is empty"));
  EXPECT_THAT(errorOf("1,"), HasSubstr("item 2 is empty"));
  EXPECT_THAT(errorOf(",1"), HasSubstr("item 1 is empty"));
}

TEST(FrameSpec, ReversedRange) {
  const std::string e = errorOf("1,10-5");
  EXPECT_THAT(e, HasSubstr("frame spec \"1,10-5\""));
  EXPECT_THAT(e, HasSubstr("item \"10-5\""));
  EXPECT_THAT(e, HasSubstr("ends before it starts (10 > 5)"));
  EXPECT_THAT(errorOf("-1--5"), HasSubstr("ends before it starts (-1 > -5)"));
}

TEST(FrameSpec, MalformedItemsNameTheItem) {
  EXPECT_THAT(errorOf("x"), HasSubstr("item \"x\": expected a frame number"));
  EXPECT_THAT(errorOf("1-"), HasSubstr("item \"1-\": missing the last frame"));
  EXPECT_THAT(errorOf("-"), HasSubstr("item \"-\": missing a frame number"));
  EXPECT_THAT(errorOf("1-x"), HasSubstr("expected the last frame of the range at \"x\""));
  EXPECT_THAT(errorOf("1-10x"), HasSubstr("item \"1-10x\": missing the step"));
  EXPECT_THAT(errorOf("1-10x0"), HasSubstr("item \"1-10x0\": the step must be at least 1"));
  EXPECT_THAT(errorOf("1-10x-2"), HasSubstr("expected the step at \"-2\""));
  EXPECT_THAT(errorOf("5x2"), HasSubstr("a step needs a range"));
  EXPECT_THAT(errorOf("1-10x2x3"), HasSubstr("unexpected \"x3\""));
  EXPECT_THAT(errorOf("1-2-3"), HasSubstr("unexpected \"-3\""));
  EXPECT_THAT(errorOf("1a"), HasSubstr("unexpected \"a\""));
  EXPECT_THAT(errorOf("+5"), HasSubstr("expected a frame number at \"+5\""));
  EXPECT_THAT(errorOf("1 - 5"), HasSubstr("unexpected \" - 5\""));
  EXPECT_THAT(errorOf("1.5"), HasSubstr("unexpected \".5\""));
  EXPECT_THAT(errorOf("--1"), HasSubstr("expected a frame number at \"-1\""));
  // Valid items before a bad one do not hide it.
  EXPECT_THAT(errorOf("1-3,5,abc"), HasSubstr("item \"abc\""));
}

TEST(FrameSpec, OverflowIsReportedNotWrapped) {
  EXPECT_THAT(errorOf("99999999999999999999999"), HasSubstr("out of range"));
  EXPECT_THAT(errorOf("99999999999999999999999"), HasSubstr("99999999999999999999999"));
  EXPECT_THAT(errorOf(std::to_string(kMaxFrameSpecFrame + 1)), HasSubstr("out of range"));
  EXPECT_THAT(errorOf("-" + std::to_string(kMaxFrameSpecFrame + 1)), HasSubstr("out of range"));
  EXPECT_THAT(errorOf("1-2147483648"), HasSubstr("out of range"));
  EXPECT_THAT(errorOf("1-10x99999999999999999999"), HasSubstr("the step 9999"));
}

TEST(FrameSpec, AbsurdCountIsRefused) {
  EXPECT_THAT(errorOf("1-" + std::to_string(kMaxFrameSpecCount + 1)),
              HasSubstr("expands to more than 1000000 frames"));
  EXPECT_THAT(errorOf("-10000000-10000000"), HasSubstr("expands to more than"));
  // The limit counts the whole spec, so several halves add up.
  EXPECT_THAT(errorOf("1-600000,1-600000"), HasSubstr("expands to more than"));
}

}  // namespace
}  // namespace mimic
