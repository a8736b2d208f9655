#pragma once
// The viewer's keyboard, in ImGui 1.86's terms, shared by its two hosts so that a script types
// keys through exactly the path a window does.
//
// In a window, ImGui's GLFW backend fills io.KeysDown[] indexed by GLFW key codes (printable
// keys are their ASCII codes, GLFW_KEY_A == 'A'), maps ImGui's named keys onto them
// (io.KeyMap[ImGuiKey_Space] = GLFW_KEY_SPACE, ...) and derives io.KeyCtrl, KeyShift and KeyAlt
// from the left and right modifier keys. The offscreen host does the same by hand:
// mapKeysLikeGlfwBackend() installs the backend's io.KeyMap, and feedKeysLikeGlfwBackend() sets
// io.KeysDown[] to the GLFW keys held and the modifiers from them, as the backend's key
// callback does; typed characters go to io.AddInputCharacter() as its char callback does.
//
// Reading keys: chordPressed() is true in the frame a chord's key goes down with exactly its
// modifiers; pressedShortcut() looks the viewer's own shortcuts (hid::viewerShortcuts(), the
// one table the keymap also refuses) up for a scope. Callers decide whether a scope applies
// (no text field active, the mouse over the curve editor, ...).
//
// Key names are the keymap's (hid::keyNames(): A-Z, 0-9, Space, Left, ..., Delete).

#include <optional>
#include <string>
#include <vector>

#include "mimic/hid/keymap.h"

struct ImGuiIO;

namespace mimic {

// The io.KeysDown index of a key name, -1 for a name that is not a key.
int imguiKeyIndex(const std::string& keyName);
// The GLFW key code of a key name (GLFW_KEY_*), -1 for a name that is not a key.
int glfwKeyCode(const std::string& keyName);
// The GLFW keys held to type `chord`: the left modifiers, then the key.
std::vector<int> glfwKeysOf(const hid::KeyChord& chord);

void mapKeysLikeGlfwBackend(ImGuiIO& io);
// `held`: GLFW key codes down in this frame (every other key is up).
void feedKeysLikeGlfwBackend(ImGuiIO& io, const std::vector<int>& held);

bool chordPressed(const hid::KeyChord& chord, bool repeat = false);
// The command of the viewer's shortcut in `scope` pressed this frame, if any.
std::optional<std::string> pressedShortcut(hid::ShortcutScope scope);

}  // namespace mimic
