#pragma once
// Undoable edits of a WrinkleMask, the operations the viewer's mask editor calls.
//
// Each edit is a MaskCommand and MaskHistory keeps the undo and redo stacks: the EditCommand /
// EditHistory of util/edit_history.h, which the curve editor shares (apply() changes the mask
// completely or not at all, revert() restores it exactly, a new command clears the redo stack,
// the caller keeps the mask alive).
//
// Knot-line insertion ("the mask allows adding new wrinkles", paper section 3): a new row or
// column of control points is inserted so that the new knot line lies on the old surface at
// the chosen parameter; wrinkles and characteristic points are re-indexed so that they keep
// their place on the face.

#include <memory>
#include <string>
#include <vector>

#include "mimic/mask/wrinkle_mask.h"
#include "mimic/util/edit_history.h"
#include "mimic/util/expected.h"

namespace mimic {

using MaskCommand = EditCommand<WrinkleMask>;

std::unique_ptr<MaskCommand> moveControlPoint(int i, int j, glm::dvec3 position);
// Inserts a knot line of `axis` at global parameter `at` (strictly inside a patch).
std::unique_ptr<MaskCommand> insertKnotLine(IsoAxis axis, double at);
std::unique_ptr<MaskCommand> addWrinkle(Wrinkle wrinkle);
std::unique_ptr<MaskCommand> renameWrinkle(std::string id, std::string newId);
std::unique_ptr<MaskCommand> deleteWrinkle(std::string id);
std::unique_ptr<MaskCommand> setWrinkleEmphasis(std::string id, double emphasis);
std::unique_ptr<MaskCommand> moveCharacteristicPoint(std::string id, glm::dvec2 uv);

using MaskHistory = EditHistory<WrinkleMask>;

// The knot-line insertion itself, without undo: returns the index of the new knot line.
Expected<int> insertKnotLineInPlace(WrinkleMask& mask, IsoAxis axis, double at);

}  // namespace mimic
