#include "mimic/viewer/viewer_script.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "mimic/hid/keymap.h"
#include "mimic/hid/recording.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_edit.h"
#include "mimic/util/atomic_file.h"
#include "mimic/viewer/curve_editor.h"
#include "mimic/viewer/recent_files.h"
#include "mimic/viewer/viewer_keys.h"
#include "mimic/viewer/viewer_transfer.h"

namespace mimic {

namespace {

// Argument kinds: w word, n number, i integer, t channel target, p path, b on|off; a kind in
// brackets is optional (only at the end).
struct ActionSpec {
  const char* name;
  std::vector<std::string> args;
  const char* help;
};

const std::vector<ActionSpec>& actionSpecs() {
  static const std::vector<ActionSpec> specs = {
      {"slider",
       {"ACTION:w", "VALUE:n", "[linked]:w"},
       "set a facial action's slider (linked: both sides)"},
      {"preset", {"NAME:w"}, "apply an expression preset"},
      {"age", {"YEARS:n"}, "set the age slider"},
      {"emphasis", {"WRINKLE:w", "VALUE:n"}, "set a wrinkle's emphasis"},
      {"select", {"WRINKLE:w"}, "select a wrinkle (none: clear the selection)"},
      {"overlay",
       {"wrinkles|points|wireframe|timings|muscles|forces|cylinder:w", "on|off:b"},
       "toggle an overlay"},
      {"mask-edit", {"on|off:b"}, "mask editing: control points show and drag"},
      {"select-point", {"I:i", "J:i"}, "select control point (I, J) (-1 -1: none)"},
      {"move-point", {"I:i", "J:i", "DX:n", "DY:n", "DZ:n"}, "move a control point by mm"},
      {"drag-point", {"I:i", "J:i", "X:n", "Y:n"}, "drag a control point to window pixel (X, Y)"},
      {"rename-wrinkle", {"WRINKLE:w", "NEW:w"}, "rename a wrinkle of the mask"},
      {"delete-wrinkle", {"WRINKLE:w"}, "delete a wrinkle of the mask"},
      {"add-wrinkle",
       {"ID:w", "u|v:w", "LINE:i", "FROM:i", "TO:i", "[symmetric|asymmetric]:w"},
       "add a wrinkle along knot line LINE from knot FROM to TO"},
      {"insert-knot", {"u|v:w", "AT:n"}, "insert a knot line of the mask at parameter AT"},
      {"mask-emphasis", {"WRINKLE:w", "VALUE:n"}, "set a wrinkle's emphasis in the mask"},
      {"camera", {"YAW:n", "PITCH:n"}, "look from this direction and frame the face"},
      {"orbit", {"DX:n", "DY:n"}, "orbit as a left drag of (DX, DY) pixels does"},
      {"pan", {"DX:n", "DY:n"}, "pan as a middle drag of (DX, DY) pixels does"},
      {"zoom", {"STEPS:n"}, "zoom as wheel steps do (positive: closer)"},
      {"frame-all", {}, "frame the face (the F key)"},
      {"frame", {"N:i"}, "move the playhead to frame N"},
      {"step", {"N:i"}, "step the playhead N frames (negative: back)"},
      {"play",
       {"N:i", "[SECONDS]:n"},
       "draw N frames while playing, each SECONDS of real time (default 1 / fps)"},
      {"loop", {"on|off:b"}, "loop playback over the frame range"},
      {"key", {"[TARGET]:t", "[VALUE]:n"}, "key every changed slider, or TARGET at the playhead"},
      {"move-key",
       {"TARGET:t", "INDEX:i", "DFRAMES:n", "DVALUE:n"},
       "move a key (snapped to frames)"},
      {"delete-key", {"TARGET:t", "INDEX:i"}, "delete a key"},
      {"interpolation",
       {"TARGET:t", "INDEX:i", "constant|linear|bezier:w"},
       "set a key's interpolation"},
      {"channel", {"TARGET:t"}, "show a channel in the curve editor"},
      {"select-keys",
       {"INDEX:i", "[INDEX]:i", "[INDEX]:i", "[INDEX]:i"},
       "select keys of the shown channel"},
      {"channels",
       {"TARGET:t", "[TARGET]:t", "[TARGET]:t", "[TARGET]:t"},
       "show several channels in the curve editor"},
      {"select-key",
       {"TARGET:t", "FRAME:n", "[add|toggle]:w"},
       "select the key of a shown channel at FRAME (as a click, Shift+click)"},
      {"select-box",
       {"FRAME0:n", "VALUE0:n", "FRAME1:n", "VALUE1:n", "[add|toggle]:w"},
       "select the keys inside a box (as a drag on empty space)"},
      {"select-all", {}, "select every key of the shown channels (A)"},
      {"select-none", {}, "clear the key selection (Alt+A)"},
      {"move-selection",
       {"DFRAMES:n", "DVALUE:n", "[nosnap]:w"},
       "move the selected keys (the earliest snaps to a frame)"},
      {"key-frame", {"FRAME:n"}, "numeric entry: move the active key to FRAME"},
      {"key-value", {"VALUE:n"}, "numeric entry: set the active key's value"},
      {"handle-type",
       {"free|aligned|vector|auto|auto-clamped:w", "[left|right|both]:w"},
       "set the handle type of the selected keys"},
      {"drag-handle",
       {"TARGET:t", "FRAME:n", "left|right:w", "DFRAMES:n", "DVALUE:n"},
       "drag a handle of the key at FRAME by (DFRAMES, DVALUE)"},
      {"selection-interpolation",
       {"constant|linear|bezier:w"},
       "set the interpolation of the selected keys"},
      {"extrapolation",
       {"constant|linear|cyclic:w"},
       "set the extrapolation of the shown channels"},
      {"copy-keys", {}, "copy the selected keys (Ctrl+C)"},
      {"paste-keys", {"FRAME:n"}, "paste the copied keys, the earliest at FRAME"},
      {"frame-keys", {"all|selected:w"}, "fit the curve editor to all / the selected keys"},
      {"curve-shortcut",
       {"NAME:w"},
       "a curve editor shortcut: select-all select-none frame-all frame-selected delete copy "
       "paste"},
      {"range", {"START:i", "END:i"}, "set the scene's frame range"},
      {"transfer-panel", {"on|off:b"}, "open or close the transfer panel (File > Transfer)"},
      {"face",
       {"PATH:p", "[UNITS]:w"},
       "transfer: load a face mesh (units mm, cm, m or mm per unit)"},
      {"face-of-scene", {"PATH:p"}, "transfer: the face and points of a transferred scene"},
      {"landmark",
       {"ID:w", "X:n", "Y:n", "[Z]:n"},
       "transfer: place a point where window pixel (X, Y) sees the face, or with Z on the "
       "surface nearest (X, Y, Z) mm"},
      {"remove-landmark", {"ID:w"}, "transfer: remove a placed point"},
      {"landmarks",
       {"load|save:w", "PATH:p"},
       "transfer: load or save the points as landmarks JSON"},
      {"placing", {"on|off:b"}, "transfer: clicks on the face place the selected point"},
      {"transfer", {}, "transfer: run (after the first run: rerun from the last state)"},
      {"recent", {}, "print File > Open Recent's list (missing files marked)"},
      {"open-recent", {"N:i"}, "File > Open Recent's Nth file (1: the most recent)"},
      {"autosave", {}, "write the autosave now (when there are unsaved changes)"},
      {"recover", {"yes|no:w"}, "answer the recovery prompt: recover the autosave or discard it"},
      {"undo", {}, "undo the last edit"},
      {"redo", {}, "redo"},
      {"frames", {"N:i"}, "draw N frames, each advancing the skin by the frame time"},
      {"log-timings",
       {"on|off:b"},
       "log each drawn frame's overlay timings (ms): simulation, substeps, bulge, normals, "
       "draw (llvmpipe or GPU time, one frame late), ui, and the whole frame's wall time"},
      {"settle", {}, "simulate the skin to rest under the current pose"},
      {"click", {"X:n", "Y:n"}, "left click at window pixel (X, Y)"},
      {"drag",
       {"X0:n", "Y0:n", "X1:n", "Y1:n", "[left|middle|right]:w", "[hold]:w"},
       "drag with a mouse button (hold: keep it down until `release`, for a screenshot)"},
      {"release", {}, "release the button a `drag ... hold` keeps down"},
      {"open", {"PATH:p"}, "open a scene, as File > Open (a bad file goes to the status line)"},
      {"save", {"[PATH]:p"}, "save the scene (to PATH: save as)"},
      {"quit", {}, "quit as the window's close button (prompts on unsaved changes)"},
      {"screenshot", {"PATH:p"}, "write the window as PNG"},
      {"mesh", {"PATH:p"}, "write the displayed face mesh (.obj .ply .glb ...)"},
      {"hid",
       {"replay|event:w", "FILE|DEVICE:w", "[CONTROL]:w", "[VALUE]:i"},
       "replay a hid-recorder file, or one raw control value, through the live device path"},
      {"virtual",
       {"knob|fader|button:w", "N:i", "[VALUE]:i"},
       "turn a virtual dial box knob by VALUE detents, move a fader to VALUE, click a button"},
      {"learn", {"TARGET|cancel:w"}, "learn mode for a slider (then move a control)"},
      {"click-slider",
       {"TARGET:w"},
       "left click the middle of a slider (action:<id>, age, emphasis:<id>) as last drawn"},
      {"press", {"CHORD:w"}, "press a key chord of the keymap (Space, K, Shift+Left)"},
      {"keyboard",
       {"CHORD:w", "[X]:n", "[Y]:n"},
       "type a key chord (Ctrl+Z, Space, Alt+A) through ImGui's keyboard as a window's keys "
       "arrive, the mouse over window pixel (X, Y)"},
      {"type", {"TEXT:w"}, "type characters into the text field that has the keyboard"},
      {"record", {"start|stop:w"}, "start (and play) or stop a take from the devices"},
      {"panel", {"devices|dialbox:w", "on|off:b"}, "show the Devices or Virtual dial box panel"},
  };
  return specs;
}

const ActionSpec* findSpec(const std::string& name) {
  for (const ActionSpec& s : actionSpecs())
    if (name == s.name) return &s;
  return nullptr;
}

char kindOf(const std::string& arg) {
  return arg.back();
}
bool optional(const std::string& arg) {
  return arg.front() == '[';
}
std::string argName(const std::string& arg) {
  return arg.substr(0, arg.size() - 2);
}

std::optional<double> parseNumber(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> parseInt(const std::string& s) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < -1000000000L || v > 1000000000L) return std::nullopt;
  return int(v);
}

// Splits a line into words; double quotes group blanks; # starts a comment outside quotes.
Expected<std::vector<std::string>> splitWords(const std::string& line) {
  std::vector<std::string> words;
  std::string word;
  bool inWord = false, quoted = false;
  for (char c : line) {
    if (quoted) {
      if (c == '"')
        quoted = false;
      else
        word += c;
      continue;
    }
    if (c == '#') break;
    if (c == '"') {
      quoted = inWord = true;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      if (inWord) words.push_back(std::move(word));
      word.clear();
      inWord = false;
    } else {
      word += c;
      inWord = true;
    }
  }
  if (quoted) return Error{"unterminated quote"};
  if (inWord) words.push_back(std::move(word));
  return words;
}

Status checkLine(const std::vector<std::string>& words) {
  const ActionSpec* spec = findSpec(words[0]);
  if (!spec) {
    std::string known;
    for (const ActionSpec& s : actionSpecs())
      known += (known.empty() ? "" : ", ") + std::string(s.name);
    return Error{"unknown action '" + words[0] + "' (known: " + known + ")"};
  }
  size_t required = 0;
  for (const std::string& a : spec->args)
    if (!optional(a)) ++required;
  const size_t given = words.size() - 1;
  if (given < required || given > spec->args.size()) {
    std::string usage = spec->name;
    for (const std::string& a : spec->args) usage += " " + argName(a);
    return Error{"'" + words[0] + "' takes " +
                 (required == spec->args.size()
                      ? std::to_string(required)
                      : std::to_string(required) + " to " + std::to_string(spec->args.size())) +
                 " argument(s), got " + std::to_string(given) + " (usage: " + usage + ")"};
  }
  for (size_t i = 0; i < given; ++i) {
    const std::string& a = spec->args[i];
    const std::string& w = words[i + 1];
    const std::string what = words[0] + ": " + argName(a) + " '" + w + "'";
    switch (kindOf(a)) {
      case 'n':
        if (!parseNumber(w)) return Error{what + " is not a number"};
        break;
      case 'i':
        if (!parseInt(w)) return Error{what + " is not an integer"};
        break;
      case 't':
        if (!channelTargetFromString(w))
          return Error{what + " is not a channel (action:<id>, age or emphasis:<id>)"};
        break;
      case 'b':
        if (w != "on" && w != "off") return Error{what + " must be on or off"};
        break;
      default:
        break;
    }
  }
  if (words[0] == "slider" && given == 3 && words[3] != "linked")
    return Error{"slider: the third word must be 'linked', got '" + words[3] + "'"};
  if (words[0] == "interpolation" && words[3] != "constant" && words[3] != "linear" &&
      words[3] != "bezier")
    return Error{"interpolation: mode '" + words[3] + "' must be constant, linear or bezier"};
  if (words[0] == "overlay" && words[1] != "wrinkles" && words[1] != "points" &&
      words[1] != "wireframe" && words[1] != "timings" && words[1] != "muscles" &&
      words[1] != "forces" && words[1] != "cylinder")
    return Error{"overlay: '" + words[1] +
                 "' must be wrinkles, points, wireframe, timings, muscles, forces or cylinder"};
  if ((words[0] == "add-wrinkle" || words[0] == "insert-knot") &&
      words[words[0] == "add-wrinkle" ? 2 : 1] != "u" &&
      words[words[0] == "add-wrinkle" ? 2 : 1] != "v")
    return Error{words[0] + ": the axis must be u or v"};
  if (words[0] == "add-wrinkle" && given == 6 && words[6] != "symmetric" &&
      words[6] != "asymmetric")
    return Error{"add-wrinkle: kind '" + words[6] + "' must be symmetric or asymmetric"};
  if (words[0] == "drag" && given == 6 && words[6] != "hold")
    return Error{"drag: the sixth word must be 'hold', got '" + words[6] + "'"};
  if (words[0] == "drag" && given >= 5 && words[5] != "left" && words[5] != "middle" &&
      words[5] != "right")
    return Error{"drag: button '" + words[5] + "' must be left, middle or right"};
  if (words[0] == "hid" && words[1] == "replay" && given != 2)
    return Error{"hid: usage: hid replay FILE.hid"};
  if (words[0] == "hid" && words[1] == "event" && given != 4)
    return Error{"hid: usage: hid event DEVICE CONTROL VALUE"};
  if (words[0] == "hid" && words[1] != "replay" && words[1] != "event")
    return Error{"hid: '" + words[1] + "' must be replay or event"};
  if (words[0] == "virtual") {
    if (words[1] != "knob" && words[1] != "fader" && words[1] != "button")
      return Error{"virtual: '" + words[1] + "' must be knob, fader or button"};
    if ((words[1] == "button") != (given == 2))
      return Error{
          "virtual: usage: virtual knob N DETENTS, virtual fader N POSITION, virtual "
          "button N"};
  }
  if (words[0] == "record" && words[1] != "start" && words[1] != "stop")
    return Error{"record: '" + words[1] + "' must be start or stop"};
  if (words[0] == "panel" && words[1] != "devices" && words[1] != "dialbox")
    return Error{"panel: '" + words[1] + "' must be devices or dialbox"};
  if (words[0] == "press" || words[0] == "keyboard")
    if (Expected<hid::KeyChord> c = hid::parseKeyChord(words[1]); !c)
      return Error{words[0] + ": " + c.error().message};
  if (words[0] == "keyboard" && given == 2)
    return Error{"keyboard: give both X and Y (or neither)"};
  if (words[0] == "recover" && words[1] != "yes" && words[1] != "no")
    return Error{"recover: '" + words[1] + "' must be yes or no"};
  if (words[0] == "landmarks" && words[1] != "load" && words[1] != "save")
    return Error{"landmarks: '" + words[1] + "' must be load or save"};
  if ((words[0] == "frames" || words[0] == "play") && *parseInt(words[1]) < 0)
    return Error{words[0] + ": N must be >= 0"};
  if (words[0] == "play" && given == 2 && !(*parseNumber(words[2]) >= 0.0))
    return Error{"play: SECONDS must be >= 0"};
  const auto oneOf = [&](size_t i, std::initializer_list<const char*> allowed) -> Status {
    if (i > given) return {};
    std::string list;
    for (const char* a : allowed) {
      if (words[i] == a) return {};
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    return Error{words[0] + ": '" + words[i] + "' must be one of " + list};
  };
  Status word;
  if (words[0] == "select-key") word = oneOf(3, {"add", "toggle"});
  if (words[0] == "select-box") word = oneOf(5, {"add", "toggle"});
  if (words[0] == "move-selection") word = oneOf(3, {"nosnap"});
  if (words[0] == "handle-type") {
    if (!handleTypeFromString(words[1]))
      word = Error{"handle-type: '" + words[1] +
                   "' must be one of free, aligned, vector, auto, auto-clamped"};
    else
      word = oneOf(2, {"left", "right", "both"});
  }
  if (words[0] == "drag-handle") word = oneOf(3, {"left", "right"});
  if (words[0] == "selection-interpolation") word = oneOf(1, {"constant", "linear", "bezier"});
  if (words[0] == "frame-keys") word = oneOf(1, {"all", "selected"});
  if (words[0] == "extrapolation") word = oneOf(1, {"constant", "linear", "cyclic"});
  if (words[0] == "curve-shortcut" && !curveShortcutFromString(words[1]))
    word = Error{"curve-shortcut: unknown shortcut '" + words[1] +
                 "' (select-all, select-none, frame-all, frame-selected, delete, copy, paste)"};
  if (!word) return word;
  return {};
}

// Runs one action; the error's `badInput` flag goes to the summary.
struct ActionError {
  std::string message;
  bool badInput = true;
};

class Runner {
 public:
  Runner(OffscreenViewer& host, const ScriptOptions& options, ScriptSummary& summary)
      : host_(host), viewer_(host.viewer()), options_(options), summary_(summary) {}

  std::optional<ActionError> run(const std::vector<std::string>& w);

 private:
  Status drawFrame(double elapsed, const OffscreenMouse& mouse) {
    ++summary_.framesDrawn;
    const auto start = std::chrono::steady_clock::now();
    Status st = host_.frame(elapsed, mouse);
    const double wallMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (logTimings_ && st) logFrameTimings(wallMs);
    return st;
  }
  // The overlay's numbers, and the host's whole frame as the wall clock saw it.
  void logFrameTimings(double wallMs) {
    const ViewerFrameStats& f = viewer_.stats();
    char line[200];
    std::snprintf(line, sizeof line,
                  "timings: simulation %.3f substeps %d bulge %.3f normals %.3f draw %.3f ui %.3f "
                  "frame %.3f",
                  f.simulationMs, f.substeps, f.bulgeMs, f.normalsMs, f.drawMs, f.uiMs, wallMs);
    log(line);
  }
  // A frame with the mouse where a held drag left it, else outside the window.
  Status drawFrame(double elapsed) { return drawFrame(elapsed, held_ ? *held_ : OffscreenMouse{}); }
  void log(const std::string& line) {
    if (options_.log) options_.log(line);
  }
  static std::optional<ActionError> refused(const Status& st) {
    if (st) return std::nullopt;
    return ActionError{st.error().message, true};
  }
  static std::optional<ActionError> failed(const Status& st) {
    if (st) return std::nullopt;
    return ActionError{st.error().message, false};
  }
  std::optional<ActionError> drag(float x0, float y0, float x1, float y1, int button,
                                  bool hold = false);
  std::optional<ActionError> release();
  // Types `chord` (held for one frame, then released), the mouse at `mouse` if given.
  std::optional<ActionError> typeChord(const hid::KeyChord& chord,
                                       std::optional<glm::vec2> mouse = std::nullopt);
  // The mask editor's actions; nullopt when `w` is not one of them.
  std::optional<std::optional<ActionError>> runMaskAction(const std::vector<std::string>& w);
  std::optional<ActionError> runDevices(const std::vector<std::string>& w);
  std::optional<std::optional<ActionError>> runCurveAction(const std::vector<std::string>& w);

  OffscreenViewer& host_;
  Viewer& viewer_;
  const ScriptOptions& options_;
  ScriptSummary& summary_;
  std::optional<OffscreenMouse> held_;  // a drag held down
  bool logTimings_ = false;
};

std::optional<ActionError> Runner::release() {
  if (!held_) return std::nullopt;
  OffscreenMouse m = *held_;
  held_.reset();
  for (bool& b : m.down) b = false;
  if (auto e = failed(drawFrame(0.0, m))) return e;
  return failed(drawFrame(0.0, OffscreenMouse{}));
}

std::optional<ActionError> Runner::typeChord(const hid::KeyChord& chord,
                                             std::optional<glm::vec2> mouse) {
  OffscreenMouse m = held_ ? *held_ : OffscreenMouse{};
  if (mouse) {
    m.x = mouse->x;
    m.y = mouse->y;
    // Hover first, so the panel under the cursor knows it before the key arrives.
    if (auto e = failed(drawFrame(0.0, m))) return e;
  }
  OffscreenKeyboard keys;
  keys.held = glfwKeysOf(chord);
  ++summary_.framesDrawn;
  if (auto e = failed(host_.frame(0.0, m, keys))) return e;
  return failed(drawFrame(0.0, m));
}

std::optional<ActionError> Runner::drag(float x0, float y0, float x1, float y1, int button,
                                        bool hold) {
  if (auto e = release()) return e;
  OffscreenMouse m;
  m.x = x0;
  m.y = y0;
  // Hover, press, move in steps, release: as a hand would, so ImGui sees each transition.
  if (auto e = failed(drawFrame(0.0, m))) return e;
  m.down[button] = true;
  if (auto e = failed(drawFrame(0.0, m))) return e;
  constexpr int kSteps = 4;
  for (int i = 1; i <= kSteps; ++i) {
    m.x = x0 + (x1 - x0) * float(i) / kSteps;
    m.y = y0 + (y1 - y0) * float(i) / kSteps;
    if (auto e = failed(drawFrame(0.0, m))) return e;
  }
  if (hold) {
    held_ = m;
    return std::nullopt;
  }
  m.down[button] = false;
  if (auto e = failed(drawFrame(0.0, m))) return e;
  m.x = m.y = -1.0f;
  return failed(drawFrame(0.0, m));
}

std::optional<std::optional<ActionError>> Runner::runMaskAction(const std::vector<std::string>& w) {
  ViewerDocument& doc = viewer_.document();
  const std::string& a = w[0];
  auto num = [&](size_t i) { return *parseNumber(w[i]); };
  auto integer = [&](size_t i) { return *parseInt(w[i]); };
  auto wrinkle = [&](const std::string& id) -> std::optional<ActionError> {
    if (doc.mask().findWrinkle(id)) return std::nullopt;
    return ActionError{"unknown wrinkle '" + id + "'"};
  };
  if (a == "mask-edit") {
    viewer_.setMaskEditing(w[1] == "on");
    return std::optional<ActionError>{};
  }
  if (a == "select-point") return refused(viewer_.selectControlPoint(integer(1), integer(2)));
  if (a == "move-point") {
    const ControlGrid& g = doc.mask().grid;
    const int i = integer(1), j = integer(2);
    if (auto e = refused(viewer_.selectControlPoint(i, j))) return e;
    return refused(viewer_.moveControlPoint(i, j, g.at(i, j) + glm::dvec3(num(3), num(4), num(5))));
  }
  if (a == "drag-point")
    return refused(
        viewer_.dragControlPointTo(integer(1), integer(2), float(num(3)), float(num(4))));
  if (a == "rename-wrinkle") {
    if (auto e = wrinkle(w[1])) return e;
    return refused(doc.editMask(renameWrinkle(w[1], w[2])));
  }
  if (a == "delete-wrinkle") {
    if (auto e = wrinkle(w[1])) return e;
    return refused(doc.editMask(deleteWrinkle(w[1])));
  }
  if (a == "mask-emphasis") {
    if (auto e = wrinkle(w[1])) return e;
    return refused(doc.editMask(setWrinkleEmphasis(w[1], num(2))));
  }
  if (a == "add-wrinkle") {
    Wrinkle wr;
    wr.id = w[1];
    wr.axis = w[2] == "u" ? IsoAxis::U : IsoAxis::V;
    wr.line = integer(3);
    wr.from = integer(4);
    wr.to = integer(5);
    wr.kind = w.size() == 7 && w[6] == "asymmetric" ? BulgeKind::Asymmetric : BulgeKind::Symmetric;
    return refused(doc.editMask(addWrinkle(wr)));
  }
  if (a == "insert-knot")
    return refused(doc.editMask(insertKnotLine(w[1] == "u" ? IsoAxis::U : IsoAxis::V, num(2))));
  return std::nullopt;
}

// The curve editor's actions; nullopt when `w` is not one of them.
std::optional<std::optional<ActionError>> Runner::runCurveAction(
    const std::vector<std::string>& w) {
  ViewerDocument& doc = viewer_.document();
  CurveEditor& editor = viewer_.curveEditor();
  const std::string& a = w[0];
  auto num = [&](size_t i) { return *parseNumber(w[i]); };
  auto target = [&](size_t i) { return *channelTargetFromString(w[i]); };
  auto mode = [&](size_t i) {
    return w.size() <= i   ? SelectMode::Replace
           : w[i] == "add" ? SelectMode::Add
                           : SelectMode::Toggle;
  };
  const double fps = doc.scene().fps;
  if (a == "channels") {
    std::vector<ChannelTarget> targets;
    for (size_t i = 1; i < w.size(); ++i) {
      if (!doc.scene().findChannel(target(i)))
        return ActionError{w[i] + " has no channel (no keys)"};
      targets.push_back(target(i));
    }
    editor.show(std::move(targets));
    // Draw once so the editor frames the channels as the panel does.
    return failed(drawFrame(0.0));
  }
  if (a == "select-key") return refused(editor.selectFrames(doc, target(1), {num(2)}, mode(3)));
  if (a == "select-box") {
    // Through the drawn editor's pixels, as a mouse box does.
    const CurveView& view = viewer_.curveView();
    const glm::vec2 p0 = view.toPixel({num(1) / fps, num(2)});
    const glm::vec2 p1 = view.toPixel({num(3) / fps, num(4)});
    editor.select(keysInBox(view, editor.curves(doc), p0, p1), mode(5));
    return std::optional<ActionError>{};
  }
  if (a == "select-all") {
    editor.selectAll(doc);
    return std::optional<ActionError>{};
  }
  if (a == "select-none") {
    editor.selectNone();
    return std::optional<ActionError>{};
  }
  if (a == "move-selection")
    return refused(editor.moveSelection(doc, num(1) / fps, num(2), w.size() < 4));
  if (a == "key-frame") return refused(editor.setKeyFrame(doc, num(1)));
  if (a == "key-value") return refused(editor.setKeyValue(doc, num(1)));
  if (a == "handle-type") {
    const HandleSides sides = w.size() < 3 || w[2] == "both" ? HandleSides::Both
                              : w[2] == "left"               ? HandleSides::Left
                                                             : HandleSides::Right;
    return refused(editor.setHandleType(doc, sides, *handleTypeFromString(w[1])));
  }
  if (a == "drag-handle") {
    const ChannelTarget t = target(1);
    const std::vector<ChannelTarget>& shown = editor.shown();
    const auto it = std::find(shown.begin(), shown.end(), t);
    if (it == shown.end()) return ActionError{w[1] + " is not shown in the curve editor"};
    const Channel* channel = doc.scene().findChannel(t);
    std::optional<size_t> key;
    for (size_t k = 0; channel && k < channel->curve.keys.size(); ++k)
      if (std::abs(channel->curve.keys[k].time * fps - num(2)) <= 1e-6) key = k;
    if (!key) return ActionError{w[1] + " has no key at frame " + w[2]};
    const HandleSide side = w[3] == "left" ? HandleSide::Left : HandleSide::Right;
    const glm::dvec2 to = channel->curve.keys[*key].handle(side) + glm::dvec2(num(4) / fps, num(5));
    return refused(editor.moveHandle(doc, {size_t(it - shown.begin()), *key}, side, to));
  }
  if (a == "selection-interpolation")
    return refused(editor.setInterpolation(doc, *interpolationFromString(w[1])));
  if (a == "extrapolation")
    return refused(editor.setExtrapolation(doc, *extrapolationFromString(w[1])));
  if (a == "copy-keys") return refused(editor.copy(doc));
  if (a == "paste-keys") return refused(editor.paste(doc, num(1) / fps));
  if (a == "frame-keys") {
    if (w[1] == "all")
      editor.frameAll(doc);
    else
      editor.frameSelected(doc);
    return std::optional<ActionError>{};
  }
  if (a == "curve-shortcut") return refused(editor.run(doc, *curveShortcutFromString(w[1])));
  return std::nullopt;
}

std::optional<ActionError> Runner::run(const std::vector<std::string>& w) {
  ViewerDocument& doc = viewer_.document();
  const std::string& a = w[0];
  auto num = [&](size_t i) { return *parseNumber(w[i]); };
  auto integer = [&](size_t i) { return *parseInt(w[i]); };
  auto target = [&](size_t i) { return *channelTargetFromString(w[i]); };
  auto checkTarget = [&](const ChannelTarget& t) { return refused(doc.validateTarget(t)); };

  if (a == "slider") return refused(doc.setAmplitude(w[1], num(2), w.size() == 4));
  if (a == "preset") return refused(doc.applyPreset(w[1]));
  if (a == "age") return refused(doc.setAge(num(1)));
  if (a == "emphasis") return refused(doc.setEmphasis(w[1], num(2)));
  if (a == "select") {
    if (w[1] == "none") {
      viewer_.selectWrinkle(-1);
      return std::nullopt;
    }
    const auto& ws = doc.mask().wrinkles;
    for (size_t i = 0; i < ws.size(); ++i)
      if (ws[i].id == w[1]) {
        viewer_.selectWrinkle(int(i));
        return std::nullopt;
      }
    return ActionError{"unknown wrinkle '" + w[1] + "'"};
  }
  if (a == "overlay") {
    const bool on = w[2] == "on";
    ViewerOverlays& o = viewer_.overlays();
    (w[1] == "wrinkles"    ? o.wrinkles
     : w[1] == "points"    ? o.points
     : w[1] == "wireframe" ? o.wireframe
     : w[1] == "muscles"   ? o.muscles
     : w[1] == "forces"    ? o.forces
     : w[1] == "cylinder"  ? o.cylinder
                           : o.timings) = on;
    return std::nullopt;
  }
  if (auto handled = runMaskAction(w)) return *handled;
  if (a == "camera") {
    if (std::abs(num(2)) >= 89.0) return ActionError{"camera: pitch must be within (-89, 89)"};
    viewer_.camera().yawDegrees = float(num(1));
    viewer_.camera().pitchDegrees = float(num(2));
    viewer_.frameAll();
    return std::nullopt;
  }
  if (a == "orbit") {
    viewer_.camera().orbit(float(num(1)), float(num(2)));
    return std::nullopt;
  }
  if (a == "pan") {
    viewer_.camera().pan(float(num(1)), float(num(2)), float(viewer_.layout().viewportHeight));
    return std::nullopt;
  }
  if (a == "zoom") {
    viewer_.camera().zoom(float(num(1)));
    return std::nullopt;
  }
  if (a == "frame-all") {
    viewer_.frameAll();
    return std::nullopt;
  }
  if (a == "frame") {
    const Scene& s = doc.scene();
    if (integer(1) < s.frameStart || integer(1) > s.frameEnd)
      return ActionError{"frame " + w[1] + " is outside the scene's range " +
                         std::to_string(s.frameStart) + "-" + std::to_string(s.frameEnd)};
    doc.setFrame(integer(1));
    return std::nullopt;
  }
  if (a == "step") {
    viewer_.stepFrame(integer(1));
    return std::nullopt;
  }
  if (a == "loop") {
    viewer_.setLoop(w[1] == "on");
    return std::nullopt;
  }
  if (a == "play") {
    // Each drawn frame takes SECONDS of the (script's) clock; by default one scene frame, so
    // every frame is shown; longer ones drop frames as a slow machine would.
    const double frameTime = w.size() == 3 ? num(2) : 1.0 / doc.scene().fps;
    viewer_.setPlaying(true);
    for (int i = 0; i < integer(1) && viewer_.playing(); ++i)
      if (auto e = failed(drawFrame(frameTime))) return e;
    viewer_.setPlaying(false);
    return std::nullopt;
  }
  if (a == "key") {
    if (w.size() == 1) return refused(doc.keyChanged());
    const ChannelTarget t = target(1);
    if (auto e = checkTarget(t)) return e;
    return refused(doc.insertKey(t, doc.time(), w.size() == 3 ? num(2) : doc.poseValue(t)));
  }
  if (a == "move-key") {
    if (integer(2) < 0) return ActionError{"move-key: INDEX must be >= 0"};
    return refused(
        doc.moveKeys(target(1), {size_t(integer(2))}, num(3) / doc.scene().fps, num(4), true));
  }
  if (a == "delete-key") {
    if (integer(2) < 0) return ActionError{"delete-key: INDEX must be >= 0"};
    return refused(doc.deleteKeys(target(1), {size_t(integer(2))}));
  }
  if (a == "interpolation") {
    if (integer(2) < 0) return ActionError{"interpolation: INDEX must be >= 0"};
    const Interpolation mode = w[3] == "constant" ? Interpolation::Constant
                               : w[3] == "linear" ? Interpolation::Linear
                                                  : Interpolation::Bezier;
    return refused(doc.setInterpolation(target(1), {size_t(integer(2))}, mode));
  }
  if (a == "channel") {
    const ChannelTarget t = target(1);
    if (!doc.scene().findChannel(t)) return ActionError{toString(t) + " has no channel (no keys)"};
    viewer_.showChannel(t);
    return std::nullopt;
  }
  if (a == "select-keys") {
    KeySelection keys;
    for (size_t i = 1; i < w.size(); ++i) {
      if (integer(i) < 0) return ActionError{"select-keys: INDEX must be >= 0"};
      keys.push_back(size_t(integer(i)));
    }
    return refused(viewer_.selectKeys(keys));
  }
  if (a == "range") return refused(doc.setFrameRange(integer(1), integer(2)));
  if (auto e = runCurveAction(w)) return *e;
  TransferPanel& transfer = viewer_.transferPanel();
  // Transfer actions behave as the panel does: an error goes to the status line (and the log)
  // and the script carries on, so a test can check what the user would read.
  auto toStatus = [&](const Status& st) -> std::optional<ActionError> {
    if (!st) log("status: " + viewer_.status());
    return std::nullopt;
  };
  if (a == "transfer-panel") {
    transfer.setOpen(w[1] == "on");
    return std::nullopt;
  }
  if (a == "face") return toStatus(transfer.loadFace(w[1], w.size() == 3 ? w[2] : "mm"));
  if (a == "face-of-scene") return toStatus(transfer.loadScene(w[1]));
  if (a == "landmark") {
    if (!transfer.session()) return toStatus(transfer.placeNear(w[1], {}));
    if (w.size() == 5) return toStatus(transfer.placeNear(w[1], {num(2), num(3), num(4)}));
    // As a click: draw a frame first so the layout and camera are those on screen.
    if (auto e = failed(drawFrame(0.0))) return e;
    return toStatus(transfer.placeAtScreen(w[1], {float(num(2)), float(num(3))}));
  }
  if (a == "remove-landmark") return toStatus(transfer.removePoint(w[1]));
  if (a == "landmarks")
    return toStatus(w[1] == "load" ? transfer.loadLandmarks(w[2]) : transfer.saveLandmarks(w[2]));
  if (a == "placing") {
    transfer.setPlacing(w[1] == "on");
    return std::nullopt;
  }
  if (a == "transfer") return toStatus(transfer.run());
  if (a == "recent") {
    const std::vector<std::filesystem::path>& files = viewer_.recentFiles().files();
    for (size_t i = 0; i < files.size(); ++i) {
      std::error_code ec;
      log("recent " + std::to_string(i + 1) + ": " + files[i].string() +
          (std::filesystem::exists(files[i], ec) ? "" : " (missing)"));
    }
    if (files.empty()) log("recent: none");
    return std::nullopt;
  }
  if (a == "open-recent") {
    if (integer(1) < 1) return ActionError{"open-recent: N must be >= 1"};
    return toStatus(viewer_.openRecent(size_t(integer(1) - 1)));
  }
  if (a == "autosave") {
    Expected<bool> wrote = viewer_.autosaveNow();
    if (!wrote) return failed(wrote.error());
    log(*wrote ? "wrote " + viewer_.autosaveFile().string() : "autosave: nothing unsaved");
    return std::nullopt;
  }
  if (a == "recover") {
    if (!viewer_.recoveryOffered()) return ActionError{"no autosave waits to be recovered"};
    return failed(viewer_.recover(w[1] == "yes"));
  }
  if (a == "undo") {
    if (transfer.placing() ? !transfer.undo() : !doc.undo()) return ActionError{"nothing to undo"};
    return std::nullopt;
  }
  if (a == "redo") {
    if (transfer.placing() ? !transfer.redo() : !doc.redo()) return ActionError{"nothing to redo"};
    return std::nullopt;
  }
  if (a == "log-timings") {
    logTimings_ = w[1] == "on";
    return std::nullopt;
  }
  if (a == "frames") {
    for (int i = 0; i < integer(1); ++i)
      if (auto e = failed(drawFrame(options_.frameTime))) return e;
    return std::nullopt;
  }
  if (a == "settle") {
    const SettleSummary s = viewer_.settle();
    if (!s.converged)
      log("settle: the skin did not come to rest within " + std::to_string(s.seconds) + " s");
    return std::nullopt;
  }
  if (a == "click") return drag(float(num(1)), float(num(2)), float(num(1)), float(num(2)), 0);
  if (a == "drag") {
    const int button = w.size() < 6 || w[5] == "left" ? 0 : w[5] == "right" ? 1 : 2;
    return drag(float(num(1)), float(num(2)), float(num(3)), float(num(4)), button, w.size() == 7);
  }
  if (a == "release") return release();
  if (a == "keyboard") {
    std::optional<glm::vec2> at;
    if (w.size() == 4) at = glm::vec2(float(num(2)), float(num(3)));
    if (auto e = typeChord(*hid::parseKeyChord(w[1]), at)) return e;
    if (!viewer_.status().empty()) log("status: " + viewer_.status());
    return std::nullopt;
  }
  if (a == "type") {
    OffscreenKeyboard keys;
    keys.text = w[1];
    ++summary_.framesDrawn;
    if (auto e = failed(host_.frame(0.0, held_ ? *held_ : OffscreenMouse{}, keys))) return e;
    return failed(drawFrame(0.0));
  }
  if (a == "open") {
    if (!viewer_.openScene(w[1])) log("status: " + viewer_.status());
    return std::nullopt;
  }
  if (a == "save") {
    Status st = w.size() == 2 ? viewer_.saveSceneAs(w[1]) : viewer_.saveScene();
    if (!st) return failed(st);
    log("wrote " + doc.path().string());
    return std::nullopt;
  }
  if (a == "quit") {
    viewer_.requestQuit();
    return std::nullopt;
  }
  if (a == "screenshot") {
    // Two frames with the clock stopped: ImGui lays out windows that appeared in the first.
    for (int i = 0; i < 2; ++i)
      if (auto e = failed(drawFrame(0.0))) return e;
    Expected<RgbaImage> image = host_.readPixels();
    if (!image) return ActionError{image.error().message, false};
    if (auto e = failed(writePng(w[1], image->width, image->height, image->rgba))) return e;
    ++summary_.screenshots;
    log("wrote " + w[1]);
    return std::nullopt;
  }
  if (a == "mesh") {
    if (auto e = failed(drawFrame(0.0))) return e;
    Expected<MeshFormat> format = meshFormatFromPath(w[1]);
    if (!format) return ActionError{format.error().message, true};
    MeshWriteOptions o;
    o.name = "mimic_viewer_face";
    if (auto e = failed(writeMesh(w[1], viewer_.displayedMesh(), o))) return e;
    log("wrote " + w[1]);
    return std::nullopt;
  }
  if (a == "click-slider") {
    if (auto e = failed(drawFrame(0.0))) return e;  // lay the panels out first
    const std::optional<ViewerDevices::SliderRect> r = viewer_.devices().sliderRect(w[1]);
    if (!r)
      return ActionError{"click-slider: no slider '" + w[1] +
                         "' on screen (action:<id>, age, emphasis:<id> of the selected wrinkle)"};
    const glm::vec2 c = 0.5f * (r->min + r->max);
    return drag(c.x, c.y, c.x, c.y, 0);
  }
  if (a == "hid" || a == "virtual" || a == "learn" || a == "press" || a == "record" || a == "panel")
    return runDevices(w);
  return ActionError{"unknown action '" + a + "'"};
}

std::optional<ActionError> Runner::runDevices(const std::vector<std::string>& w) {
  ViewerDevices& devices = viewer_.devices();
  ViewerDocument& doc = viewer_.document();
  const std::string& a = w[0];
  auto integer = [&](size_t i) { return *parseInt(w[i]); };
  // The status line carries what a device did wrong; a script shows it.
  auto statusAfter = [&](std::optional<ActionError> e) {
    if (!e && viewer_.statusIsError()) log("status: " + viewer_.status());
    return e;
  };
  if (a == "hid" && w[1] == "replay") {
    Expected<hid::HidRecording> rec = hid::loadHidRecording(w[2]);
    if (!rec) return ActionError{rec.error().message};
    if (Status st = devices.replay(*rec, std::filesystem::path(w[2]).filename().string()); !st) {
      if (!devices.replaying()) return ActionError{st.error().message};
      log("status: " + st.error().message);
    }
    // Real time: frames of the script's frame time until every event went through.
    for (int i = 0; devices.replaying() && i < 1000000; ++i)
      if (auto e = failed(drawFrame(options_.frameTime))) return e;
    return statusAfter(failed(drawFrame(options_.frameTime)));
  }
  if (a == "hid") {
    if (Status st = devices.input().inject(w[2], w[3], integer(4)); !st)
      return ActionError{st.error().message};
    return statusAfter(failed(drawFrame(options_.frameTime)));
  }
  if (a == "virtual") {
    const int n = integer(2);
    const int count = w[1] == "knob"    ? hid::kVirtualKnobs
                      : w[1] == "fader" ? hid::kVirtualFaders
                                        : hid::kVirtualButtons;
    if (n < 1 || n > count)
      return ActionError{"virtual " + w[1] + " " + w[2] + ": N must be 1.." +
                         std::to_string(count)};
    if (w[1] == "knob") {
      if (std::abs(integer(3)) > 10000) return ActionError{"virtual knob: at most 10000 detents"};
      devices.dialBox().turn(n - 1, integer(3));
    } else if (w[1] == "fader") {
      if (integer(3) < 0 || integer(3) > 255)
        return ActionError{"virtual fader: POSITION must be 0..255"};
      devices.dialBox().setFader(n - 1, integer(3));
    } else {
      devices.dialBox().click(n - 1);
    }
    return statusAfter(failed(drawFrame(options_.frameTime)));
  }
  if (a == "learn") {
    if (w[1] == "cancel") {
      devices.input().cancelLearn();
      return std::nullopt;
    }
    if (w[1] != "playhead" && w[1].rfind("command:", 0) != 0) {
      const std::optional<ChannelTarget> t = channelTargetFromString(w[1]);
      if (!t)
        return ActionError{"learn: '" + w[1] +
                           "' is not a target (action:<id>, age, emphasis:<id>, playhead, "
                           "command:<name>)"};
      if (auto e = refused(doc.validateTarget(*t))) return e;
    }
    devices.input().beginLearn(w[1]);
    return std::nullopt;
  }
  if (a == "press") {
    // Typed through ImGui's keyboard, so the keymap's own key handling runs.
    const hid::KeyChord chord = *hid::parseKeyChord(w[1]);
    if (!devices.keymap().command(chord))
      return ActionError{"press: " + w[1] + " is not in the keymap"};
    return statusAfter(typeChord(chord));
  }
  if (a == "record") {
    if ((w[1] == "start") == devices.recording())
      return ActionError{w[1] == "start" ? "record: a take is already recording"
                                         : "record: no take is recording"};
    if (w[1] == "start")
      devices.startRecording(viewer_);
    else
      devices.stopRecording(viewer_);
    log("status: " + viewer_.status());
    return std::nullopt;
  }
  if (a == "panel") {
    (w[1] == "devices" ? devices.showDevices : devices.showDialBox) = w[2] == "on";
    return std::nullopt;
  }
  return ActionError{"unknown action '" + a + "'"};
}

}  // namespace

Expected<Script> parseScript(const std::string& text, const std::string& name) {
  Script script;
  script.name = name;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    Expected<std::vector<std::string>> words = splitWords(line);
    if (!words) return Error{name + ":" + std::to_string(number) + ": " + words.error().message};
    if (words->empty()) continue;
    if (Status st = checkLine(*words); !st)
      return Error{name + ":" + std::to_string(number) + ": " + st.error().message};
    script.lines.push_back({number, std::move(*words)});
  }
  return script;
}

Expected<Script> loadScript(const std::filesystem::path& path) {
  Expected<std::string> text = readFile(path);
  if (!text) return text.error();
  return parseScript(*text, path.string());
}

ScriptSummary runScript(const Script& script, OffscreenViewer& host, const ScriptOptions& options) {
  ScriptSummary summary;
  if (!(options.frameTime > 0.0 && options.frameTime <= 1.0)) {
    summary.ok = false;
    summary.message = "script frame time must be in (0, 1] s";
    return summary;
  }
  Runner runner(host, options, summary);
  // One frame first, so the layout (viewport size, camera) exists before any action.
  if (Status st = host.frame(0.0); !st) {
    summary.ok = false;
    summary.message = script.name + ": " + st.error().message;
    return summary;
  }
  for (const ScriptLine& line : script.lines) {
    if (std::optional<ActionError> e = runner.run(line.words)) {
      summary.ok = false;
      summary.badInput = e->badInput;
      summary.message =
          script.name + ":" + std::to_string(line.line) + ": " + line.words[0] + ": " + e->message;
      return summary;
    }
  }
  return summary;
}

std::string scriptActionSummary() {
  std::string out;
  for (const ActionSpec& s : actionSpecs()) {
    std::string usage = s.name;
    for (const std::string& a : s.args) usage += " " + argName(a);
    out +=
        "  " + usage + std::string(usage.size() < 44 ? 44 - usage.size() : 1, ' ') + s.help + "\n";
  }
  return out;
}

}  // namespace mimic
