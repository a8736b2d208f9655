#pragma once
// CurveEditor: the timeline's curve editor without ImGui or GL: the channels it shows (one or
// several, drawn in one plot), the selection of their keys, the clipboard, the visible range,
// and its edits. The Timeline panel maps the mouse and the keyboard onto these calls and the
// viewer's script actions call them directly, so both take the same path.
//
// Contract. Every edit is one entry of the document's undo history, made of the core's curve
// commands (curve_edit.h) on each channel it touches (ViewerDocument::editCurves), so an edit
// changes the scene's curves exactly as those commands do and undo restores them bit for bit.
// An edit that needs a selection and has none, or names a key that does not exist, is an
// Error and changes nothing. After an edit the selection follows the edited keys to where
// they are (moved keys may trade places; pasted keys become the selection).
//
// Selection. KeyRef indices refer to shown() (curve) and to the key order of that curve; the
// selection is kept sorted and unique. Document changes the editor did not make (undo, another
// panel) can renumber or remove keys: prune(), which the panel calls every frame, follows each
// selected key by its time and drops the ones that are gone. The active key (numeric entry) is
// the key clicked last if it is still selected, else the first selected one.
//
// Times are seconds; frames are the scene's (time = frame / fps). Moves snap by default: the
// earliest selected key lands on a whole frame and every selected key moves by the same
// offset. Paste puts the earliest copied key at the given time and pastes each copied
// channel's keys into the same channel (created if it has no keys), replacing keys at the
// same times; pasted channels are shown.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mimic/anim/curve_edit.h"
#include "mimic/anim/scene.h"
#include "mimic/util/expected.h"
#include "mimic/viewer/curve_view.h"
#include "mimic/viewer/viewer_document.h"

namespace mimic {

enum class SelectMode { Replace, Add, Toggle };

// What the editor's keyboard shortcuts do (window mode, the mouse over the editor).
enum class CurveShortcut {
  SelectAll,       // A
  SelectNone,      // Alt+A
  FrameAll,        // Home
  FrameSelected,   // F
  Delete,          // Delete, X
  Copy,            // Ctrl+C
  PasteAtPlayhead  // Ctrl+V
};
const char* toString(CurveShortcut shortcut);
std::optional<CurveShortcut> curveShortcutFromString(const std::string& name);

struct CurveFramingOptions {
  double padding = 0.08;      // of each span, each side
  double minFrames = 10.0;    // the smallest time span, frames
  double minValueSpan = 0.1;  // the smallest value span
};

class CurveEditor {
 public:
  // Channels. show() replaces the shown channels and clears the selection; toggleShown() adds
  // or removes one, keeping the selection of the others. Both ask for a frame-all.
  void show(std::vector<ChannelTarget> targets);
  void toggleShown(const ChannelTarget& target);
  const std::vector<ChannelTarget>& shown() const { return shown_; }
  bool isShown(const ChannelTarget& target) const;
  // The curves of the shown channels, aligned with shown(); null for a target without keys.
  std::vector<const Curve*> curves(const ViewerDocument& doc) const;

  // Selection.
  const std::vector<KeyRef>& selection() const { return selection_; }
  bool isSelected(KeyRef ref) const;
  void select(const std::vector<KeyRef>& keys, SelectMode mode);
  void selectAll(const ViewerDocument& doc);
  void selectNone() { selection_.clear(); }
  // Keys of a shown channel by index, or by frame (a key at that frame's time, to within a
  // millionth of a frame).
  Status selectIndices(const ViewerDocument& doc, const ChannelTarget& target,
                       const KeySelection& keys, SelectMode mode);
  Status selectFrames(const ViewerDocument& doc, const ChannelTarget& target,
                      const std::vector<double>& frames, SelectMode mode);
  void prune(const ViewerDocument& doc);
  std::optional<KeyRef> activeKey() const;
  // The selected key indices of shown curve `curve`, ascending.
  KeySelection selectedKeysOf(size_t curve) const;

  // Edits (one undo entry each).
  // The offset a move of `dt` seconds becomes once snapped (the earliest selected key on a
  // whole frame); dt itself without a selection.
  double snappedOffset(const ViewerDocument& doc, double dt) const;
  Status moveSelection(ViewerDocument& doc, double dt, double dv, bool snap = true);
  Status setKeyFrame(ViewerDocument& doc, double frame);  // the active key to this frame
  Status setKeyValue(ViewerDocument& doc, double value);  // the active key's value
  Status setInterpolation(ViewerDocument& doc, Interpolation mode);
  Status setHandleType(ViewerDocument& doc, HandleSides sides, HandleType type);
  // The extrapolation of every shown channel that has keys.
  Status setExtrapolation(ViewerDocument& doc, Extrapolation mode);
  Status moveHandle(ViewerDocument& doc, KeyRef key, HandleSide side, glm::dvec2 position);
  Status deleteSelection(ViewerDocument& doc);
  Status copy(const ViewerDocument& doc);
  bool hasClipboard() const { return !clipboard_.empty(); }
  Status paste(ViewerDocument& doc, double time);

  // The visible range. framingAll() fits every key of the shown channels, framingSelected()
  // the selected keys and their shown handles; with nothing to fit, the scene's frame range
  // (one frame either side) and values [0, 1].
  CurveRange framingAll(const ViewerDocument& doc, const CurveFramingOptions& o = {}) const;
  CurveRange framingSelected(const ViewerDocument& doc, const CurveFramingOptions& o = {}) const;
  const CurveRange& range() const { return range_; }
  void setRange(const CurveRange& range) { range_ = range; }
  void frameAll(const ViewerDocument& doc) { range_ = framingAll(doc); }
  void frameSelected(const ViewerDocument& doc) { range_ = framingSelected(doc); }
  // True once after show()/toggleShown(): the panel frames all on its next draw.
  bool takeFramingRequest();

  // Runs a keyboard shortcut (the paste goes to the playhead).
  Status run(ViewerDocument& doc, CurveShortcut shortcut);

 private:
  // Selects, per shown curve, the keys at `times` (exact), after an edit moved them there.
  void selectTimes(const ViewerDocument& doc,
                   const std::vector<std::pair<ChannelTarget, std::vector<double>>>& times);
  std::optional<size_t> shownIndex(const ChannelTarget& target) const;
  // The selected keys' times, so that prune() can follow keys renumbered by edits it did not
  // make; forget() after a selection change made without the document at hand.
  void remember(const ViewerDocument& doc);
  void forget() {
    times_.clear();
    activeTime_.reset();
  }

  std::vector<ChannelTarget> shown_;
  std::vector<KeyRef> selection_;
  std::optional<KeyRef> active_;
  std::vector<double> times_;  // of selection_, as last remembered (empty: unknown)
  std::optional<double> activeTime_;
  std::vector<std::pair<ChannelTarget, CurveClipboard>> clipboard_;
  CurveRange range_;
  bool framingRequested_ = true;
};

}  // namespace mimic
