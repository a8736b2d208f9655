#pragma once
// Keyboard shortcuts as data: a keymap (JSON, format "mimic-keymap", version 1) maps key
// chords to the same commands a device button fires (mapping.h), so a key and a button go
// through one command path in the viewer:
//   play_pause, key_pose, record, next_bank, previous_bank, bank:<n>, preset:<id>,
//   step:<frames> (the playhead, negative: back), learn_mode (toggles it), cancel_learn.
//
//   { "format": "mimic-keymap", "version": 1,
//     "keys": { "Space": "play_pause", "Shift+Left": "step:-10", "K": "key_pose" } }
//
// Chords are modifiers (Shift+, Ctrl+, Alt+, in any order) and one key: A-Z, 0-9, Space,
// Left, Right, Up, Down, Home, End, PageUp, PageDown, Escape, Enter, Tab, Backspace, Delete.
// Chords the viewer binds itself (viewerShortcuts(): F frame all; Ctrl+Z, Ctrl+Shift+Z, Ctrl+Y,
// Ctrl+S, Ctrl+O, Ctrl+Q; the curve editor's A, Alt+A, Home, F, Delete, X, Ctrl+C, Ctrl+V) are
// refused, so a keymap cannot take them away. data/keymap.json is the default (built
// in); the user's keymap ($XDG_CONFIG_HOME/mimic/keymap.json or ~/.config/mimic/keymap.json)
// overrides it chord by chord, and an empty string unbinds a chord. Errors name the file and
// the JSON pointer ("keymap.json: /keys/Ctrl+S: Ctrl+S is the viewer's own (save)").

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic::hid {

struct KeyChord {
  std::string key;  // canonical name: "A", "7", "Space", "Left"
  bool shift = false, ctrl = false, alt = false;
  auto operator<=>(const KeyChord&) const = default;
};

// "Shift+Left" -> {Left, shift}; an Error naming the bad part.
Expected<KeyChord> parseKeyChord(const std::string& text);
std::string toString(const KeyChord& chord);
// Every key name a chord may use, in a fixed order (for the hosts that poll keys).
const std::vector<std::string>& keyNames();
bool isKeymapCommand(const std::string& command);

// The viewer's own shortcuts: the one table the viewer's key handling reads and the keymap
// refuses. Scope: Global works wherever no text field holds the keyboard, Viewport when no
// ImGui item holds it and the mouse is not over the curve editor, CurveEditor while the mouse
// is over the curve editor.
enum class ShortcutScope { Global, Viewport, CurveEditor };
struct ViewerShortcut {
  KeyChord chord;
  // undo, redo, save, open, quit, frame_all; the curve editor's select_all, select_none,
  // frame_all, frame_selected, delete, copy, paste.
  std::string command;
  ShortcutScope scope = ShortcutScope::Global;
};
const std::vector<ViewerShortcut>& viewerShortcuts();

class Keymap {
 public:
  // The built-in default (data/keymap.json).
  static Keymap defaults();
  // Applies `text` (a keymap file) over this one; nothing changes on error.
  Status overlay(const std::string& text, const std::string& sourceName);
  // defaults() with the user's keymap over it when that file exists; a bad user file is
  // reported in `problem` and ignored.
  static Keymap load(const std::filesystem::path& userFile, std::string* problem);

  std::optional<std::string> command(const KeyChord& chord) const;
  const std::map<KeyChord, std::string>& bindings() const { return bindings_; }

 private:
  std::map<KeyChord, std::string> bindings_;
};

// $XDG_CONFIG_HOME/mimic/keymap.json or ~/.config/mimic/keymap.json (empty: no home).
std::filesystem::path userKeymapPath();

}  // namespace mimic::hid
