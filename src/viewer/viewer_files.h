#pragma once
// Private to mimic_viewer: the viewer's recent files and autosave state (recent_files.h,
// autosave.h).

#include <cstdint>
#include <filesystem>

#include "mimic/viewer/recent_files.h"

namespace mimic {

struct ViewerFiles {
  RecentFiles recent;
  std::filesystem::path recentFile;           // empty: no config folder (nothing remembered)
  std::filesystem::path stateDir;             // empty: no state folder (no autosave)
  double clock = 0.0;                         // real seconds since the last autosave check
  uint64_t autosavedRevision = ~uint64_t(0);  // the document's sceneRevision last autosaved
  std::filesystem::path recoverable;          // an autosave offered for recovery; empty: none
  bool openRecoveryPopup = false;
  bool quitHandled = false;
};

}  // namespace mimic
