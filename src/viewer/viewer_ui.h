#pragma once
// Private to mimic_viewer: the panels' own state (what is selected, what a drag holds, the
// text of the file dialog), which is not part of the document.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "mimic/anim/curve_edit.h"
#include "mimic/anim/scene.h"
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
  // Timeline: the channel shown in the curve editor and its selected keys.
  std::optional<ChannelTarget> selectedChannel;
  KeySelection selectedKeys;
  bool draggingKeys = false;
  float keyDragStartX = 0.0f, keyDragStartY = 0.0f;
  bool scrubbing = false;
  // GPU timer queries of the viewport pass, ping-ponged.
  unsigned int drawQueries[2] = {0, 0};
  uint64_t queryFrame = 0;
};

}  // namespace mimic
