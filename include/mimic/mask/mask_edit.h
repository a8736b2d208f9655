#pragma once
// Undoable edits of a WrinkleMask, the operations the viewer's mask editor calls.
//
// Each edit is a MaskCommand: apply() validates against the current mask and either changes it
// completely or not at all (returning an Error), revert() restores exactly the state before
// apply(). MaskHistory runs commands and keeps the undo and redo stacks; a new command clears
// the redo stack. The history does not own the mask: the caller keeps it alive.
//
// Knot-line insertion ("the mask allows adding new wrinkles", paper section 3): a new row or
// column of control points is inserted so that the new knot line lies on the old surface at
// the chosen parameter; wrinkles and characteristic points are re-indexed so that they keep
// their place on the face.

#include <memory>
#include <string>
#include <vector>

#include "mimic/mask/wrinkle_mask.h"
#include "mimic/util/expected.h"

namespace mimic {

class MaskCommand {
 public:
  virtual ~MaskCommand() = default;
  virtual Status apply(WrinkleMask& mask) = 0;
  virtual void revert(WrinkleMask& mask) = 0;
  virtual std::string label() const = 0;
};

std::unique_ptr<MaskCommand> moveControlPoint(int i, int j, glm::dvec3 position);
// Inserts a knot line of `axis` at global parameter `at` (strictly inside a patch).
std::unique_ptr<MaskCommand> insertKnotLine(IsoAxis axis, double at);
std::unique_ptr<MaskCommand> addWrinkle(Wrinkle wrinkle);
std::unique_ptr<MaskCommand> renameWrinkle(std::string id, std::string newId);
std::unique_ptr<MaskCommand> deleteWrinkle(std::string id);
std::unique_ptr<MaskCommand> setWrinkleEmphasis(std::string id, double emphasis);
std::unique_ptr<MaskCommand> moveCharacteristicPoint(std::string id, glm::dvec2 uv);

class MaskHistory {
 public:
  explicit MaskHistory(WrinkleMask* mask) : mask_(mask) {}

  // Applies the command; on error nothing changes and the command is dropped.
  Status execute(std::unique_ptr<MaskCommand> command);
  bool canUndo() const { return !undo_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  bool undo();
  bool redo();
  std::string undoLabel() const { return canUndo() ? undo_.back()->label() : ""; }
  std::string redoLabel() const { return canRedo() ? redo_.back()->label() : ""; }

 private:
  WrinkleMask* mask_;
  std::vector<std::unique_ptr<MaskCommand>> undo_;
  std::vector<std::unique_ptr<MaskCommand>> redo_;
};

// The knot-line insertion itself, without undo: returns the index of the new knot line.
Expected<int> insertKnotLineInPlace(WrinkleMask& mask, IsoAxis axis, double at);

}  // namespace mimic
