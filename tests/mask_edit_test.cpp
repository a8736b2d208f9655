#include "mimic/mask/mask_edit.h"

#include <cmath>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"

namespace mimic {
namespace {

TEST(MaskEdit, EveryCommandUndoesAndRedoesExactly) {
  WrinkleMask mask = referenceMask();
  const std::string original = serializeMask(mask);
  MaskHistory history(&mask);
  std::vector<std::string> states{original};
  ASSERT_TRUE(history.execute(moveControlPoint(10, 12, {1.0, 2.0, 3.0})).ok());
  states.push_back(serializeMask(mask));
  ASSERT_TRUE(history.execute(setWrinkleEmphasis("forehead_2", 2.5)).ok());
  states.push_back(serializeMask(mask));
  ASSERT_TRUE(history.execute(renameWrinkle("bunny_l", "bunny_left")).ok());
  states.push_back(serializeMask(mask));
  ASSERT_TRUE(history.execute(deleteWrinkle("mentolabial")).ok());
  states.push_back(serializeMask(mask));
  ASSERT_TRUE(history.execute(moveCharacteristicPoint("chin", {19.0, 4.0})).ok());
  states.push_back(serializeMask(mask));
  ASSERT_TRUE(history.execute(insertKnotLine(IsoAxis::V, 30.4)).ok());
  states.push_back(serializeMask(mask));
  for (size_t k = states.size() - 1; k > 0; --k) {
    ASSERT_TRUE(history.undo());
    EXPECT_EQ(serializeMask(mask), states[k - 1]) << "undo to state " << k - 1;
  }
  EXPECT_FALSE(history.undo());
  for (size_t k = 1; k < states.size(); ++k) {
    ASSERT_TRUE(history.redo());
    EXPECT_EQ(serializeMask(mask), states[k]) << "redo to state " << k;
  }
  EXPECT_FALSE(history.redo());
  // A new command after an undo drops the redo branch.
  history.undo();
  ASSERT_TRUE(history.execute(setWrinkleEmphasis("forehead_1", 0.0)).ok());
  EXPECT_FALSE(history.canRedo());
}

TEST(MaskEdit, InvalidEditsChangeNothing) {
  WrinkleMask mask = referenceMask();
  const std::string original = serializeMask(mask);
  MaskHistory history(&mask);
  EXPECT_FALSE(history.execute(moveControlPoint(-1, 0, {0, 0, 0})).ok());
  EXPECT_FALSE(history.execute(moveControlPoint(0, 0, {std::nan(""), 0, 0})).ok());
  EXPECT_FALSE(history.execute(renameWrinkle("forehead_1", "forehead_2")).ok());
  EXPECT_FALSE(history.execute(renameWrinkle("no_such", "x")).ok());
  EXPECT_FALSE(history.execute(deleteWrinkle("no_such")).ok());
  EXPECT_FALSE(history.execute(setWrinkleEmphasis("forehead_1", -2.0)).ok());
  EXPECT_FALSE(history.execute(insertKnotLine(IsoAxis::U, 3.0)).ok());  // already a knot
  EXPECT_FALSE(history.execute(insertKnotLine(IsoAxis::U, -1.5)).ok());
  Wrinkle dup = *mask.findWrinkle("forehead_1");
  EXPECT_FALSE(history.execute(addWrinkle(dup)).ok());
  Wrinkle outside = dup;
  outside.id = "outside";
  outside.line = 999;
  EXPECT_FALSE(history.execute(addWrinkle(outside)).ok());
  EXPECT_FALSE(history.canUndo());
  EXPECT_EQ(serializeMask(mask), original);
}

TEST(MaskEdit, KnotInsertionAddsAWrinkleLineOnTheOldSurface) {
  WrinkleMask mask = referenceMask();
  const WrinkleMask before = mask;
  const CardinalSurface oldSurface = before.surface();
  // Between forehead_2 and forehead_3, wherever the reference mask puts them.
  const double at =
      0.5 * (before.findWrinkle("forehead_2")->line + before.findWrinkle("forehead_3")->line) +
      0.25;
  Expected<int> line = insertKnotLineInPlace(mask, IsoAxis::V, at);
  ASSERT_TRUE(line.ok());
  EXPECT_EQ(mask.grid.nv, before.grid.nv + 1);
  const CardinalSurface newSurface = mask.surface();
  // The new knot line passes through the old surface at v = at (at its interior knots).
  for (int u = 0; u <= mask.grid.patchesU(); ++u)
    EXPECT_LT(glm::length(newSurface.position(u, *line) - oldSurface.position(u, at)), 1e-9);
  // Wrinkles keep their place on the face: their end points stay put.
  for (const Wrinkle& w : before.wrinkles) {
    const Wrinkle* moved = mask.findWrinkle(w.id);
    ASSERT_NE(moved, nullptr);
    const glm::dvec2 a = wrinkleStartUv(w), b = wrinkleStartUv(*moved);
    EXPECT_LT(glm::length(oldSurface.position(a.x, a.y) - newSurface.position(b.x, b.y)), 1e-9)
        << w.id;
  }
  // The surface away from the inserted patch is unchanged.
  EXPECT_LT(glm::length(newSurface.position(10.3, 5.5) - oldSurface.position(10.3, 5.5)), 1e-9);
  // And the new line can carry a new wrinkle.
  WrinkleMask edited = mask;
  MaskHistory history(&edited);
  Wrinkle w;
  w.id = "forehead_extra";
  w.axis = IsoAxis::V;
  w.line = *line;
  w.from = 12;
  w.to = 26;
  w.actions = {"frontalis_inner_l"};
  ASSERT_TRUE(history.execute(addWrinkle(w)).ok());
  EXPECT_TRUE(validateMask(edited).ok());
  const auto poly = wrinklePolyline(edited, *edited.findWrinkle("forehead_extra"));
  const double yAbove = wrinklePolyline(edited, *edited.findWrinkle("forehead_2")).front().y;
  const double yBelow = wrinklePolyline(edited, *edited.findWrinkle("forehead_3")).front().y;
  EXPECT_GT(poly.front().y, std::min(yAbove, yBelow));
  EXPECT_LT(poly.front().y, std::max(yAbove, yBelow));
}

TEST(MaskEdit, ColumnInsertionReindexesVerticalWrinkles) {
  WrinkleMask mask = referenceMask();
  const int before = mask.findWrinkle("nasolabial_l")->line;
  const int fromBefore = mask.findWrinkle("forehead_1")->to;
  ASSERT_TRUE(insertKnotLineInPlace(mask, IsoAxis::U, 2.5).ok());
  EXPECT_EQ(mask.findWrinkle("nasolabial_l")->line, before + 1);
  EXPECT_EQ(mask.findWrinkle("forehead_1")->to, fromBefore + 1);
  EXPECT_TRUE(validateMask(mask).ok());
}

}  // namespace
}  // namespace mimic

namespace mimic {
namespace {

// Muscles live on the mask: inserting a knot line keeps every attachment on the same point of
// the surface and every zone over the same stretch of skin.
TEST(MaskEditActions, KnotInsertionKeepsMuscleAttachmentsInPlace) {
  for (const IsoAxis axis : {IsoAxis::U, IsoAxis::V}) {
    WrinkleMask mask = referenceMask();
    const WrinkleMask before = mask;
    const double at = axis == IsoAxis::U ? 24.4 : 8.3;
    ASSERT_TRUE(insertKnotLineInPlace(mask, axis, at).ok());
    const CardinalSurface a = before.surface(), b = mask.surface();
    // Exact far from the new line; within two patches of it the refined surface differs
    // slightly (a Cardinal knot insertion is not exact), by a fraction of a millimetre.
    const auto tolerance = [&](glm::dvec2 uv) {
      const double x = axis == IsoAxis::U ? uv.x : uv.y;
      return x <= std::floor(at) - 2.0 || x >= std::floor(at) + 3.0 ? 1e-9 : 0.5;
    };
    for (size_t k = 0; k < before.actions.size(); ++k) {
      const ForceField &f0 = before.actions[k].fields[0], &f1 = mask.actions[k].fields[0];
      EXPECT_LT(
          glm::length(a.position(f0.origin.x, f0.origin.y) - b.position(f1.origin.x, f1.origin.y)),
          tolerance(f0.origin))
          << before.actions[k].id;
      EXPECT_LT(glm::length(a.position(f0.zone.centre.x, f0.zone.centre.y) -
                            b.position(f1.zone.centre.x, f1.zone.centre.y)),
                tolerance(f0.zone.centre));
      const double r0 = axis == IsoAxis::U ? f0.zone.radii.x : f0.zone.radii.y;
      const double r1 = axis == IsoAxis::U ? f1.zone.radii.x : f1.zone.radii.y;
      EXPECT_GE(r1, r0 - 1e-12);
      EXPECT_LE(r1, 2.0 * r0 + 1e-12);
    }
    EXPECT_TRUE(validateMask(mask).ok());
  }
}

}  // namespace
}  // namespace mimic
