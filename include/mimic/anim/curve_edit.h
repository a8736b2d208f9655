#pragma once
// Undoable edits of a Curve, the operations the timeline panel calls (insert, delete and move
// keys, set handle types and positions, set interpolation and extrapolation, copy and paste).
//
// Each edit is a CurveCommand and CurveHistory keeps the undo and redo stacks: the
// EditCommand / EditHistory of util/edit_history.h, which the mask editor shares (apply()
// changes the curve completely or not at all, revert() restores it bit for bit, a new command
// clears the redo stack, the caller keeps the curve alive at a fixed address).
//
// Every edit leaves a valid curve (validateCurve) whose handles are recalculated
// (recalculateHandles). Keys are addressed by index; a selection is a list of indices in any
// order (duplicates count once); an empty selection or an index past the end is an error.
//
// Collisions. Keys stay in strictly increasing time order after every edit:
// - inserting at the time of an existing key changes that key's value (its handles move with
//   it) instead of adding a key;
// - keys moved or pasted onto the time of a key that was not moved replace that key;
// - moved keys reorder freely among the others (a key moved past its neighbours trades places).
// Handles move with their keys. Moving an auto or auto-clamped handle by hand turns that key's
// auto sides into aligned ones; a vector handle moved by hand becomes free (as in Blender).

#include <memory>
#include <string>
#include <vector>

#include "mimic/anim/curve.h"
#include "mimic/util/edit_history.h"
#include "mimic/util/expected.h"

namespace mimic {

using CurveCommand = EditCommand<Curve>;

using KeySelection = std::vector<size_t>;

enum class HandleSides { Left, Right, Both };

// Copied keys, in time order, with their handles (absolute positions).
struct CurveClipboard {
  std::vector<Key> keys;
};
Expected<CurveClipboard> copyKeys(const Curve& curve, const KeySelection& keys);

std::unique_ptr<CurveCommand> insertKey(double time, double value,
                                        Interpolation interpolation = Interpolation::Bezier,
                                        HandleType handles = HandleType::AutoClamped);
std::unique_ptr<CurveCommand> deleteKeys(KeySelection keys);
std::unique_ptr<CurveCommand> moveKeys(KeySelection keys, double dt, double dv);
std::unique_ptr<CurveCommand> setHandleType(KeySelection keys, HandleSides sides, HandleType type);
std::unique_ptr<CurveCommand> setHandlePosition(size_t key, HandleSide side, glm::dvec2 position);
std::unique_ptr<CurveCommand> setInterpolation(KeySelection keys, Interpolation mode);
std::unique_ptr<CurveCommand> setExtrapolation(Extrapolation mode);
// Pastes the clipboard's keys shifted by (timeOffset, valueOffset).
std::unique_ptr<CurveCommand> pasteKeys(CurveClipboard clipboard, double timeOffset,
                                        double valueOffset = 0.0);

using CurveHistory = EditHistory<Curve>;

// The edits themselves, without undo; on error the curve is unchanged. They return where the
// edited keys are afterwards, so that the panel can keep them selected.
Expected<size_t> insertKeyInPlace(Curve& curve, double time, double value,
                                  Interpolation interpolation = Interpolation::Bezier,
                                  HandleType handles = HandleType::AutoClamped);
Status deleteKeysInPlace(Curve& curve, const KeySelection& keys);
Expected<KeySelection> moveKeysInPlace(Curve& curve, const KeySelection& keys, double dt,
                                       double dv);
Expected<KeySelection> pasteKeysInPlace(Curve& curve, const CurveClipboard& clipboard,
                                        double timeOffset, double valueOffset = 0.0);

}  // namespace mimic
