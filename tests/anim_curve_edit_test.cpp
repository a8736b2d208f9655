// Curve edits: each command's effect, its undo restoring the exact state, redo, collisions,
// copy and paste with an offset, and errors that leave the curve alone.
#include "mimic/anim/curve_edit.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace mimic {
namespace {

using ::testing::HasSubstr;

// == on doubles treats -0 and 0 alike; undo must restore the bits.
bool sameBits(const Curve& a, const Curve& b) {
  if (a.keys.size() != b.keys.size() || a.extrapolation != b.extrapolation) return false;
  const auto eq = [](double x, double y) {
    return std::bit_cast<uint64_t>(x) == std::bit_cast<uint64_t>(y);
  };
  for (size_t i = 0; i < a.keys.size(); ++i) {
    const Key &p = a.keys[i], &q = b.keys[i];
    if (!eq(p.time, q.time) || !eq(p.value, q.value) || !eq(p.left.x, q.left.x) ||
        !eq(p.left.y, q.left.y) || !eq(p.right.x, q.right.x) || !eq(p.right.y, q.right.y) ||
        p.interpolation != q.interpolation || p.leftType != q.leftType ||
        p.rightType != q.rightType)
      return false;
  }
  return true;
}

Curve sample() {
  Curve c;
  for (auto [t, v] : {std::pair{0.0, 0.0}, {1.0, 1.0}, {2.5, -0.5}, {4.0, 0.25}, {5.0, 1.0}}) {
    Expected<size_t> i = insertKeyInPlace(c, t, v);
    EXPECT_TRUE(i.ok());
  }
  c.keys[2].leftType = HandleType::Free;
  c.keys[2].rightType = HandleType::Aligned;
  c.keys[2].left = {2.0, -0.4};
  c.keys[2].right = {3.1, -0.2};
  c.keys[3].interpolation = Interpolation::Linear;
  recalculateHandles(c);
  return c;
}

std::vector<double> times(const Curve& c) {
  std::vector<double> t;
  for (const Key& k : c.keys) t.push_back(k.time);
  return t;
}

// Runs the command through a history and checks: it applied (curve valid, changed), undo
// restores the exact state, redo restores the exact edited state (where `c` is left).
Curve runAndUndo(Curve& c, std::unique_ptr<CurveCommand> cmd) {
  const Curve before = c;
  CurveHistory h(&c);
  const std::string label = cmd->label();
  Status st = h.execute(std::move(cmd));
  EXPECT_TRUE(st.ok()) << st.error().message;
  EXPECT_TRUE(validateCurve(c).ok()) << label;
  const Curve after = c;
  EXPECT_FALSE(sameBits(after, before)) << label << " changed nothing";
  EXPECT_EQ(h.undoLabel(), label);
  EXPECT_TRUE(h.undo());
  EXPECT_TRUE(sameBits(c, before)) << label << ": undo";
  EXPECT_FALSE(h.canUndo());
  EXPECT_TRUE(h.redo());
  EXPECT_TRUE(sameBits(c, after)) << label << ": redo";
  return after;
}

TEST(AnimCurveEdit, InsertKeepsOrderAndReplacesAtAnExistingTime) {
  Curve c = sample();
  Curve after = runAndUndo(c, insertKey(3.0, 2.0));
  EXPECT_EQ(times(after), (std::vector<double>{0, 1, 2.5, 3, 4, 5}));
  EXPECT_EQ(after.keys[3].value, 2.0);
  EXPECT_EQ(after.keys[3].leftType, HandleType::AutoClamped);
  EXPECT_EQ(evaluateCurve(after, 3.0), 2.0);
  // Before the first and after the last.
  c = sample();
  EXPECT_EQ(times(runAndUndo(c, insertKey(-1.0, 0.0))).front(), -1.0);
  EXPECT_EQ(times(runAndUndo(c, insertKey(9.0, 0.0))).back(), 9.0);
  // At an existing key's time: that key's value changes, its free handle moves with it.
  c = sample();
  const Key old = c.keys[2];
  after = runAndUndo(c, insertKey(2.5, 0.5, Interpolation::Constant));
  ASSERT_EQ(after.keys.size(), 5u);
  EXPECT_EQ(after.keys[2].value, 0.5);
  EXPECT_EQ(after.keys[2].interpolation, old.interpolation);  // settings kept
  EXPECT_EQ(after.keys[2].leftType, HandleType::Free);
  EXPECT_DOUBLE_EQ(after.keys[2].left.y, old.left.y + 1.0);
  EXPECT_EQ(after.keys[2].left.x, old.left.x);
  // Into an empty curve.
  Curve empty;
  Expected<size_t> at = insertKeyInPlace(empty, 2.0, 3.0);
  ASSERT_TRUE(at.ok());
  EXPECT_EQ(*at, 0u);
  EXPECT_EQ(evaluateCurve(empty, 100.0), 3.0);
}

TEST(AnimCurveEdit, DeleteKeys) {
  Curve c = sample();
  Curve after = runAndUndo(c, deleteKeys({3, 1, 3}));
  EXPECT_EQ(times(after), (std::vector<double>{0, 2.5, 5}));
  c = sample();
  after = runAndUndo(c, deleteKeys({0, 1, 2, 3, 4}));
  EXPECT_TRUE(after.keys.empty());
}

TEST(AnimCurveEdit, MoveKeysKeepsTimeOrderAndResolvesCollisionsPredictably) {
  Curve c = sample();
  // A plain move: times, values and hand-set handles all shift.
  Curve after = runAndUndo(c, moveKeys({2}, 0.25, 1.0));
  EXPECT_EQ(after.keys[2].time, 2.75);
  EXPECT_EQ(after.keys[2].value, 0.5);
  EXPECT_EQ(after.keys[2].left, glm::dvec2(2.25, 0.6));
  // Moving past a neighbour reorders.
  c = sample();
  Expected<KeySelection> where = moveKeysInPlace(c, {1}, 2.0, 0.0);
  ASSERT_TRUE(where.ok());
  EXPECT_EQ(times(c), (std::vector<double>{0, 2.5, 3, 4, 5}));
  EXPECT_EQ(*where, (KeySelection{2}));
  // Onto an unmoved key: the moved key replaces it.
  c = sample();
  where = moveKeysInPlace(c, {1, 2}, 1.5, 0.0);  // 1 -> 2.5 (onto the old key 2, which moves too)
  ASSERT_TRUE(where.ok());
  EXPECT_EQ(times(c), (std::vector<double>{0, 2.5, 4, 5}));  // 2.5 -> 4 replaced the key at 4
  EXPECT_EQ(*where, (KeySelection{1, 2}));
  EXPECT_EQ(c.keys[1].value, 1.0);   // the moved key 1
  EXPECT_EQ(c.keys[2].value, -0.5);  // the moved key 2, not the old key at 4
  EXPECT_TRUE(validateCurve(c).ok());
  // Through the history as well.
  c = sample();
  after = runAndUndo(c, moveKeys({0, 4}, 1.0, -1.0));
  EXPECT_EQ(times(after), (std::vector<double>{1, 2.5, 4, 6}));
}

TEST(AnimCurveEdit, HandleTypesAndPositions) {
  Curve c = sample();
  Curve after = runAndUndo(c, setHandleType({1}, HandleSides::Both, HandleType::Vector));
  EXPECT_DOUBLE_EQ(after.keys[1].right.x, 1.0 + 1.5 / 3.0);
  EXPECT_DOUBLE_EQ(after.keys[1].right.y, 1.0 - 1.5 / 3.0);
  c = sample();
  after = runAndUndo(c, setHandleType({1, 3}, HandleSides::Left, HandleType::Free));
  EXPECT_EQ(after.keys[1].leftType, HandleType::Free);
  EXPECT_EQ(after.keys[1].rightType, HandleType::AutoClamped);
  // Moving an auto-clamped handle makes the key aligned, and the other side follows.
  c = sample();
  after = runAndUndo(c, setHandlePosition(1, HandleSide::Right, {1.5, 1.5}));
  EXPECT_EQ(after.keys[1].leftType, HandleType::Aligned);
  EXPECT_EQ(after.keys[1].rightType, HandleType::Aligned);
  EXPECT_EQ(after.keys[1].right, glm::dvec2(1.5, 1.5));
  const glm::dvec2 l = after.keys[1].left - glm::dvec2(1, 1);
  EXPECT_NEAR(l.y / l.x, 1.0, 1e-12);  // collinear with the moved handle
  // A handle dragged across its key stays on its side.
  after = runAndUndo(c, setHandlePosition(2, HandleSide::Left, {3.0, 0.0}));
  EXPECT_EQ(after.keys[2].left, glm::dvec2(2.5, 0.0));
  // Vector -> free when moved by hand.
  c = sample();
  ASSERT_TRUE(
      CurveHistory(&c).execute(setHandleType({4}, HandleSides::Both, HandleType::Vector)).ok());
  after = runAndUndo(c, setHandlePosition(4, HandleSide::Left, {4.5, 2.0}));
  EXPECT_EQ(after.keys[4].leftType, HandleType::Free);
  EXPECT_EQ(after.keys[4].rightType, HandleType::Vector);
}

TEST(AnimCurveEdit, InterpolationAndExtrapolation) {
  Curve c = sample();
  Curve after = runAndUndo(c, setInterpolation({0, 1}, Interpolation::Constant));
  EXPECT_EQ(evaluateCurve(after, 0.9), 0.0);
  EXPECT_EQ(evaluateCurve(after, 1.9), 1.0);
  c = sample();
  after = runAndUndo(c, setExtrapolation(Extrapolation::Cyclic));
  EXPECT_NEAR(evaluateCurve(after, 6.0), evaluateCurve(after, 1.0), 1e-12);
}

TEST(AnimCurveEdit, CopyPasteWithOffset) {
  Curve c = sample();
  Expected<CurveClipboard> clip = copyKeys(c, {2, 1});
  ASSERT_TRUE(clip.ok());
  ASSERT_EQ(clip->keys.size(), 2u);
  EXPECT_EQ(clip->keys[0].time, 1.0);  // in time order
  Curve after = runAndUndo(c, pasteKeys(*clip, 10.0, 0.5));
  EXPECT_EQ(times(after), (std::vector<double>{0, 1, 2.5, 4, 5, 11, 12.5}));
  EXPECT_EQ(after.keys[6].value, 0.0);
  EXPECT_EQ(after.keys[6].leftType, HandleType::Free);
  EXPECT_EQ(after.keys[6].left, c.keys[2].left + glm::dvec2(10.0, 0.5));
  // Pasting onto existing times replaces those keys.
  c = sample();
  Expected<KeySelection> where = pasteKeysInPlace(c, *clip, 3.0);  // onto 4.0; 5.5 is new
  ASSERT_TRUE(where.ok());
  EXPECT_EQ(times(c), (std::vector<double>{0, 1, 2.5, 4, 5, 5.5}));
  EXPECT_EQ(*where, (KeySelection{3, 5}));
  EXPECT_EQ(c.keys[3].value, 1.0);
}

TEST(AnimCurveEdit, BadEditsFailAndLeaveTheCurveAlone) {
  Curve c = sample();
  const Curve before = c;
  CurveHistory h(&c);
  const auto expectError = [&](std::unique_ptr<CurveCommand> cmd, const char* message) {
    Status st = h.execute(std::move(cmd));
    ASSERT_FALSE(st.ok());
    EXPECT_THAT(st.error().message, HasSubstr(message));
    EXPECT_TRUE(sameBits(c, before));
    EXPECT_FALSE(h.canUndo());
  };
  expectError(insertKey(std::nan(""), 1), "a key's time must be finite");
  expectError(insertKey(1, INFINITY), "a key's value must be finite");
  expectError(deleteKeys({}), "no keys selected");
  expectError(deleteKeys({1, 7}), "key 7 does not exist (the curve has 5 keys)");
  expectError(moveKeys({1}, INFINITY, 0), "a move must be finite");
  expectError(setHandlePosition(9, HandleSide::Left, {0, 0}), "key 9 does not exist");
  expectError(setHandlePosition(1, HandleSide::Left, {NAN, 0}), "non-finite");
  expectError(setInterpolation({5}, Interpolation::Linear), "key 5 does not exist");
  expectError(pasteKeys({}, 1.0), "the clipboard holds no keys");
  expectError(pasteKeys(*copyKeys(c, {1}), NAN), "a paste offset must be finite");
  Expected<CurveClipboard> none = copyKeys(c, {8});
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().message, "key 8 does not exist (the curve has 5 keys)");
  // A move that would overflow to infinity is refused, not half done.
  Curve far;
  ASSERT_TRUE(insertKeyInPlace(far, 0.0, 0.0).ok());
  ASSERT_TRUE(insertKeyInPlace(far, 1e308, 0.0).ok());
  const Curve farBefore = far;
  Expected<KeySelection> moved = moveKeysInPlace(far, {0, 1}, 1e308, 0.0);
  ASSERT_FALSE(moved.ok());
  EXPECT_EQ(moved.error().message, "key 1 would move out of range");
  EXPECT_TRUE(sameBits(far, farBefore));
}

TEST(AnimCurveEdit, LongRandomEditSessionUndoesToTheStart) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Curve c = sample();
  const Curve start = c;
  CurveHistory h(&c);
  std::vector<Curve> states{c};
  for (int step = 0; step < 300; ++step) {
    const size_t n = c.keys.size();
    const size_t k = n ? size_t(u(rng) * n) % n : 0;
    std::unique_ptr<CurveCommand> cmd;
    switch (step % 7) {
      case 0:
        cmd = insertKey(10 * u(rng) - 2, 2 * u(rng) - 1);
        break;
      case 1:
        cmd = n > 2 ? deleteKeys({k}) : insertKey(u(rng), u(rng));
        break;
      case 2:
        cmd = moveKeys({k, (k + 1) % std::max<size_t>(n, 1)}, 2 * u(rng) - 1, u(rng) - 0.5);
        break;
      case 3:
        cmd = setHandleType({k}, HandleSides(step % 3), HandleType(step % 5));
        break;
      case 4:
        cmd = setHandlePosition(k, HandleSide(step % 2), {c.keys[k].time + u(rng) - 0.5, u(rng)});
        break;
      case 5:
        cmd = setInterpolation({k}, Interpolation(step % 3));
        break;
      case 6:
        cmd = pasteKeys(*copyKeys(c, {k}), 3 * u(rng) - 1.5, 0.1);
        break;
    }
    ASSERT_TRUE(h.execute(std::move(cmd)).ok()) << step;
    ASSERT_TRUE(validateCurve(c).ok()) << step << ": " << validateCurve(c).error().message;
    states.push_back(c);
  }
  for (size_t i = states.size() - 1; i > 0; --i) {
    ASSERT_TRUE(h.undo());
    ASSERT_TRUE(sameBits(c, states[i - 1])) << "undo to state " << i - 1;
  }
  EXPECT_FALSE(h.undo());
  EXPECT_TRUE(sameBits(c, start));
  // A new command after undo clears the redo stack.
  ASSERT_TRUE(h.redo());
  ASSERT_TRUE(h.execute(insertKey(100, 1)).ok());
  EXPECT_FALSE(h.canRedo());
}

}  // namespace
}  // namespace mimic
