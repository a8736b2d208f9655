#pragma once
// Autosave and crash recovery for the viewer. Every ViewerOptions::autosaveSeconds of real time,
// when the document has unsaved changes that are not autosaved yet, the viewer writes it to an
// autosave file in the user's state folder (recent_files.h: $XDG_STATE_HOME/mimic/autosave, else
// ~/.local/state/mimic/autosave), keyed to the scene's path: <stem>-<16 hex digits of a hash of
// the absolute path>.mimic ("untitled.mimic" for a scene without a file). It is written as the
// scene is saved (atomically; an unsaved transfer's files beside it), and never over the user's
// file. Opening a scene whose autosave is newer than the file (or whose file is gone) offers to
// recover it: ViewerDocument::recover gives the autosaved scene, dirty, with the user's path.
// A clean save, an explicit quit and declining the recovery remove the autosave (and its files).

#include <filesystem>
#include <optional>

namespace mimic {

// The autosave file of `scenePath` (empty: untitled) in `stateDirectory`.
std::filesystem::path autosavePath(const std::filesystem::path& stateDirectory,
                                   const std::filesystem::path& scenePath);
// True when `autosave` exists and is newer than `scenePath` (or `scenePath` is empty or gone).
bool autosaveIsNewer(const std::filesystem::path& autosave, const std::filesystem::path& scenePath);
// Removes the autosave and the transfer files written beside it; missing files are no error.
void removeAutosave(const std::filesystem::path& autosave);

}  // namespace mimic
