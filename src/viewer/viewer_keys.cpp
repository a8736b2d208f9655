// The viewer's keyboard as ImGui 1.86's GLFW backend feeds it (see viewer_keys.h).
#include "mimic/viewer/viewer_keys.h"

#include <algorithm>
#include <utility>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

namespace mimic {

namespace {

struct NamedKey {
  const char* name;
  ImGuiKey imgui;  // ImGuiKey_COUNT: no ImGui name (the backend maps none)
  int glfw;
};

// The keymap's named keys; ImGui names those the GLFW backend maps (imgui_impl_glfw.cpp,
// ImGui_ImplGlfw_Init: io.KeyMap[ImGuiKey_*] = GLFW_KEY_*).
constexpr NamedKey kNamed[] = {
    {"Space", ImGuiKey_Space, GLFW_KEY_SPACE},
    {"Left", ImGuiKey_LeftArrow, GLFW_KEY_LEFT},
    {"Right", ImGuiKey_RightArrow, GLFW_KEY_RIGHT},
    {"Up", ImGuiKey_UpArrow, GLFW_KEY_UP},
    {"Down", ImGuiKey_DownArrow, GLFW_KEY_DOWN},
    {"Home", ImGuiKey_Home, GLFW_KEY_HOME},
    {"End", ImGuiKey_End, GLFW_KEY_END},
    {"PageUp", ImGuiKey_PageUp, GLFW_KEY_PAGE_UP},
    {"PageDown", ImGuiKey_PageDown, GLFW_KEY_PAGE_DOWN},
    {"Escape", ImGuiKey_Escape, GLFW_KEY_ESCAPE},
    {"Enter", ImGuiKey_Enter, GLFW_KEY_ENTER},
    {"Tab", ImGuiKey_Tab, GLFW_KEY_TAB},
    {"Backspace", ImGuiKey_Backspace, GLFW_KEY_BACKSPACE},
    {"Delete", ImGuiKey_Delete, GLFW_KEY_DELETE},
};

// The rest of the backend's io.KeyMap.
constexpr std::pair<ImGuiKey, int> kBackendExtra[] = {
    {ImGuiKey_Insert, GLFW_KEY_INSERT}, {ImGuiKey_KeyPadEnter, GLFW_KEY_KP_ENTER},
    {ImGuiKey_A, GLFW_KEY_A},           {ImGuiKey_C, GLFW_KEY_C},
    {ImGuiKey_V, GLFW_KEY_V},           {ImGuiKey_X, GLFW_KEY_X},
    {ImGuiKey_Y, GLFW_KEY_Y},           {ImGuiKey_Z, GLFW_KEY_Z},
};

bool isPrintable(const std::string& name) {
  return name.size() == 1 &&
         ((name[0] >= 'A' && name[0] <= 'Z') || (name[0] >= '0' && name[0] <= '9'));
}

}  // namespace

int imguiKeyIndex(const std::string& keyName) {
  // GLFW_KEY_A .. Z and 0 .. 9 are their ASCII codes, and the backend indexes KeysDown by them.
  if (isPrintable(keyName)) return keyName[0];
  for (const NamedKey& k : kNamed)
    if (keyName == k.name) return ImGui::GetKeyIndex(k.imgui);
  return -1;
}

int glfwKeyCode(const std::string& keyName) {
  if (isPrintable(keyName)) return keyName[0];
  for (const NamedKey& k : kNamed)
    if (keyName == k.name) return k.glfw;
  return -1;
}

std::vector<int> glfwKeysOf(const hid::KeyChord& chord) {
  std::vector<int> keys;
  if (chord.ctrl) keys.push_back(GLFW_KEY_LEFT_CONTROL);
  if (chord.shift) keys.push_back(GLFW_KEY_LEFT_SHIFT);
  if (chord.alt) keys.push_back(GLFW_KEY_LEFT_ALT);
  if (const int k = glfwKeyCode(chord.key); k >= 0) keys.push_back(k);
  return keys;
}

void mapKeysLikeGlfwBackend(ImGuiIO& io) {
  for (const NamedKey& k : kNamed) io.KeyMap[k.imgui] = k.glfw;
  for (const auto& [imgui, glfw] : kBackendExtra) io.KeyMap[imgui] = glfw;
}

void feedKeysLikeGlfwBackend(ImGuiIO& io, const std::vector<int>& held) {
  for (int k = 0; k < int(IM_ARRAYSIZE(io.KeysDown)); ++k)
    io.KeysDown[k] = std::find(held.begin(), held.end(), k) != held.end();
  // As ImGui_ImplGlfw_KeyCallback derives them.
  io.KeyCtrl = io.KeysDown[GLFW_KEY_LEFT_CONTROL] || io.KeysDown[GLFW_KEY_RIGHT_CONTROL];
  io.KeyShift = io.KeysDown[GLFW_KEY_LEFT_SHIFT] || io.KeysDown[GLFW_KEY_RIGHT_SHIFT];
  io.KeyAlt = io.KeysDown[GLFW_KEY_LEFT_ALT] || io.KeysDown[GLFW_KEY_RIGHT_ALT];
  io.KeySuper = io.KeysDown[GLFW_KEY_LEFT_SUPER] || io.KeysDown[GLFW_KEY_RIGHT_SUPER];
}

bool chordPressed(const hid::KeyChord& chord, bool repeat) {
  const ImGuiIO& io = ImGui::GetIO();
  if (chord.shift != io.KeyShift || chord.ctrl != io.KeyCtrl || chord.alt != io.KeyAlt)
    return false;
  const int k = imguiKeyIndex(chord.key);
  return k >= 0 && ImGui::IsKeyPressed(k, repeat);
}

std::optional<std::string> pressedShortcut(hid::ShortcutScope scope) {
  for (const hid::ViewerShortcut& s : hid::viewerShortcuts())
    if (s.scope == scope && chordPressed(s.chord)) return s.command;
  return std::nullopt;
}

}  // namespace mimic
