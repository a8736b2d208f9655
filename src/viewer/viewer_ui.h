#pragma once
// Private to mimic_viewer: the panels' own state (what is selected, what a drag holds, the
// text of the file dialog), which is not part of the document.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "mimic/anim/curve_edit.h"
#include "mimic/anim/scene.h"
#include "mimic/viewer/curve_editor.h"
#include "mimic/viewer/curve_view.h"
#include "mimic/viewer/viewer.h"

namespace mimic {

inline constexpr float kStatusHeight = 24.0f;
inline constexpr float kPickRadiusPixels = 10.0f;

struct Viewer::Ui {
  // Viewport drags: the button held (-1: none) and whether it moved far enough to be a drag.
  int dragButton = -1;
  bool dragMoved = false;
  // The slider being dragged: successive changes merge into one undo entry.
  std::string sliderDrag;
  bool linkSides = true;
  // File dialog.
  enum class FileAction { None, Open, SaveAs };
  FileAction fileAction = FileAction::None;
  bool openFileDialog = false;
  std::array<char, 1024> pathBuffer{};
  bool confirmQuit = false;
  // Timeline: the curve editor (shown channels, selection, clipboard, view) and what a mouse
  // drag in it is doing.
  CurveEditor curveEditor;
  CurveView curveView;  // as last drawn
  enum class CurveDrag { None, Keys, Handle, Box, Pan };
  CurveDrag curveDrag = CurveDrag::None;
  glm::vec2 curveDragStart{0.0f}, lastCurveMouse{0.0f};
  KeyRef dragHandleKey;
  HandleSide dragHandleSide = HandleSide::Right;
  bool dragClickedSelected = false;  // the press was on a key already selected, no Shift
  bool curveEditorHovered = false;
  bool scrubbing = false;
  // Numeric entry of the active key's frame and value.
  double keyFrameField = 0.0, keyValueField = 0.0;
  // GPU timer queries of the viewport pass, ping-ponged.
  unsigned int drawQueries[2] = {0, 0};
  uint64_t queryFrame = 0;
};

}  // namespace mimic
