#include "mimic/hid/keymap.h"

#include <algorithm>
#include <cstdlib>

#include "mimic/util/atomic_file.h"
#include "mimic/util/json_reader.h"

namespace mimic {
extern const char* const kEmbeddedKeymap;
}

namespace mimic::hid {
namespace {

bool isInteger(const std::string& s) {
  if (s.empty() || s.size() > 6) return false;
  const size_t start = (s[0] == '-' || s[0] == '+') ? 1 : 0;
  return start < s.size() && std::all_of(s.begin() + ptrdiff_t(start), s.end(), ::isdigit);
}

// What a chord does in the viewer, nullptr when the viewer leaves it to the keymap.
const char* reservedFor(const KeyChord& c) {
  for (const ViewerShortcut& s : viewerShortcuts())
    if (s.chord == c)
      return s.scope == ShortcutScope::CurveEditor ? "the curve editor's" : s.command.c_str();
  return nullptr;
}

}  // namespace

const std::vector<ViewerShortcut>& viewerShortcuts() {
  using S = ShortcutScope;
  static const std::vector<ViewerShortcut> table = [] {
    const std::pair<const char*, const char*> global[] = {
        {"Ctrl+Z", "undo"}, {"Ctrl+Shift+Z", "redo"}, {"Ctrl+Y", "redo"},
        {"Ctrl+S", "save"}, {"Ctrl+O", "open"},       {"Ctrl+Q", "quit"}};
    const std::pair<const char*, const char*> curve[] = {
        {"A", "select_all"},     {"Alt+A", "select_none"}, {"Home", "frame_all"},
        {"F", "frame_selected"}, {"Delete", "delete"},     {"X", "delete"},
        {"Ctrl+C", "copy"},      {"Ctrl+V", "paste"}};
    std::vector<ViewerShortcut> t;
    for (const auto& [chord, command] : global)
      t.push_back({*parseKeyChord(chord), command, S::Global});
    t.push_back({*parseKeyChord("F"), "frame_all", S::Viewport});
    for (const auto& [chord, command] : curve)
      t.push_back({*parseKeyChord(chord), command, S::CurveEditor});
    return t;
  }();
  return table;
}

const std::vector<std::string>& keyNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (char c = 'A'; c <= 'Z'; ++c) n.push_back(std::string(1, c));
    for (char c = '0'; c <= '9'; ++c) n.push_back(std::string(1, c));
    for (const char* k : {"Space", "Left", "Right", "Up", "Down", "Home", "End", "PageUp",
                          "PageDown", "Escape", "Enter", "Tab", "Backspace", "Delete"})
      n.push_back(k);
    return n;
  }();
  return names;
}

Expected<KeyChord> parseKeyChord(const std::string& text) {
  KeyChord chord;
  std::string rest = text;
  for (;;) {
    const size_t plus = rest.find('+');
    if (plus == std::string::npos || plus + 1 == rest.size()) break;
    const std::string mod = rest.substr(0, plus);
    if (mod == "Shift")
      chord.shift = true;
    else if (mod == "Ctrl")
      chord.ctrl = true;
    else if (mod == "Alt")
      chord.alt = true;
    else
      return Error{"'" + mod + "' in '" + text + "' is not a modifier (Shift, Ctrl, Alt)"};
    rest = rest.substr(plus + 1);
  }
  std::string key = rest;
  if (key.size() == 1) key[0] = char(std::toupper(static_cast<unsigned char>(key[0])));
  const auto& names = keyNames();
  if (std::find(names.begin(), names.end(), key) == names.end())
    return Error{"'" + rest + "' in '" + text +
                 "' is not a key (A-Z, 0-9, Space, Left, Right, Up, Down, Home, End, PageUp, "
                 "PageDown, Escape, Enter, Tab, Backspace, Delete)"};
  chord.key = key;
  return chord;
}

std::string toString(const KeyChord& c) {
  return std::string(c.ctrl ? "Ctrl+" : "") + (c.alt ? "Alt+" : "") + (c.shift ? "Shift+" : "") +
         c.key;
}

bool isKeymapCommand(const std::string& c) {
  for (const char* k : {"play_pause", "key_pose", "record", "next_bank", "previous_bank",
                        "learn_mode", "cancel_learn"})
    if (c == k) return true;
  if (c.rfind("preset:", 0) == 0) return c.size() > 7;
  if (c.rfind("step:", 0) == 0) return isInteger(c.substr(5));
  if (c.rfind("bank:", 0) == 0) {
    const std::string n = c.substr(5);
    return isInteger(n) && n[0] != '-' && std::atoi(n.c_str()) >= 1;
  }
  return false;
}

Keymap Keymap::defaults() {
  Keymap k;
  const Status st = k.overlay(kEmbeddedKeymap, "built-in keymap.json");
  (void)st;  // the built-in file is checked by the tests
  return k;
}

Status Keymap::overlay(const std::string& text, const std::string& sourceName) {
  JsonReader r(sourceName);
  Expected<nlohmann::json> root = r.parse(text);
  if (!root) return root.error();
  if (!root->is_object()) return Error{sourceName + ": a keymap must be a JSON object"};
  if (Status s = r.checkFormat(*root, "mimic-keymap", 1, "a Mimic keymap"); !s) return s;
  const nlohmann::json* keys = r.object(*root, "", "keys");
  std::map<KeyChord, std::string> next = bindings_;
  if (keys)
    for (const auto& [name, value] : keys->items()) {
      const std::string at = JsonReader::path("/keys", name);
      Expected<KeyChord> chord = parseKeyChord(name);
      if (!chord) {
        r.fail(at, chord.error().message);
        continue;
      }
      if (const char* what = reservedFor(*chord)) {
        r.fail(at, toString(*chord) + " is the viewer's own (" + what + ")");
        continue;
      }
      if (!value.is_string()) {
        r.fail(at, "must be a command string (\"\" unbinds)");
        continue;
      }
      const std::string command = value.get<std::string>();
      if (command.empty()) {
        next.erase(*chord);
      } else if (!isKeymapCommand(command)) {
        r.fail(at, "'" + command +
                       "' is not a command (play_pause, key_pose, record, next_bank, "
                       "previous_bank, bank:<n>, preset:<id>, step:<frames>, learn_mode, "
                       "cancel_learn)");
      } else {
        next[*chord] = command;
      }
    }
  if (!r.ok()) return r.summary();
  bindings_ = std::move(next);
  return {};
}

Keymap Keymap::load(const std::filesystem::path& userFile, std::string* problem) {
  Keymap k = defaults();
  std::error_code ec;
  if (userFile.empty() || !std::filesystem::exists(userFile, ec)) return k;
  Expected<std::string> text = readFile(userFile);
  Status st = text ? k.overlay(*text, userFile.string()) : Status(text.error());
  if (!st && problem) *problem = st.error().message + " (using the default keys)";
  return k;
}

std::optional<std::string> Keymap::command(const KeyChord& chord) const {
  auto it = bindings_.find(chord);
  if (it == bindings_.end()) return std::nullopt;
  return it->second;
}

std::filesystem::path userKeymapPath() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg)
    return std::filesystem::path(xdg) / "mimic" / "keymap.json";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".config" / "mimic" / "keymap.json";
  return {};
}

}  // namespace mimic::hid
