#include "mimic/viewer/viewer_script.h"

#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "mimic/hid/keymap.h"
#include "mimic/hid/recording.h"
#include "mimic/io/mesh_io.h"
#include "mimic/util/atomic_file.h"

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
      {"overlay", {"wrinkles|points|wireframe|timings:w", "on|off:b"}, "toggle an overlay"},
      {"camera", {"YAW:n", "PITCH:n"}, "look from this direction and frame the face"},
      {"orbit", {"DX:n", "DY:n"}, "orbit as a left drag of (DX, DY) pixels does"},
      {"pan", {"DX:n", "DY:n"}, "pan as a middle drag of (DX, DY) pixels does"},
      {"zoom", {"STEPS:n"}, "zoom as wheel steps do (positive: closer)"},
      {"frame-all", {}, "frame the face (the F key)"},
      {"frame", {"N:i"}, "move the playhead to frame N"},
      {"step", {"N:i"}, "step the playhead N frames (negative: back)"},
      {"play", {"N:i"}, "play N frames in real time, then pause"},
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
      {"range", {"START:i", "END:i"}, "set the scene's frame range"},
      {"undo", {}, "undo the last edit"},
      {"redo", {}, "redo"},
      {"frames", {"N:i"}, "draw N frames, each advancing the skin by the frame time"},
      {"settle", {}, "simulate the skin to rest under the current pose"},
      {"click", {"X:n", "Y:n"}, "left click at window pixel (X, Y)"},
      {"drag",
       {"X0:n", "Y0:n", "X1:n", "Y1:n", "[left|middle|right]:w"},
       "drag with a mouse button"},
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
      {"press", {"CHORD:w"}, "press a key chord of the keymap (Space, K, Shift+Left)"},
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
      words[1] != "wireframe" && words[1] != "timings")
    return Error{"overlay: '" + words[1] + "' must be wrinkles, points, wireframe or timings"};
  if (words[0] == "drag" && given == 5 && words[5] != "left" && words[5] != "middle" &&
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
  if (words[0] == "press")
    if (Expected<hid::KeyChord> c = hid::parseKeyChord(words[1]); !c)
      return Error{"press: " + c.error().message};
  if ((words[0] == "frames" || words[0] == "play") && *parseInt(words[1]) < 0)
    return Error{words[0] + ": N must be >= 0"};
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
  Status drawFrame(double elapsed, const OffscreenMouse& mouse = {}) {
    ++summary_.framesDrawn;
    return host_.frame(elapsed, mouse);
  }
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
  std::optional<ActionError> drag(float x0, float y0, float x1, float y1, int button);
  std::optional<ActionError> runDevices(const std::vector<std::string>& w);

  OffscreenViewer& host_;
  Viewer& viewer_;
  const ScriptOptions& options_;
  ScriptSummary& summary_;
};

std::optional<ActionError> Runner::drag(float x0, float y0, float x1, float y1, int button) {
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
  m.down[button] = false;
  if (auto e = failed(drawFrame(0.0, m))) return e;
  m.x = m.y = -1.0f;
  return failed(drawFrame(0.0, m));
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
                           : o.timings) = on;
    return std::nullopt;
  }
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
    // Real time at the scene's rate: each drawn frame is one scene frame long.
    const double frameTime = 1.0 / doc.scene().fps;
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
  if (a == "undo") {
    if (!doc.undo()) return ActionError{"nothing to undo"};
    return std::nullopt;
  }
  if (a == "redo") {
    if (!doc.redo()) return ActionError{"nothing to redo"};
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
    return drag(float(num(1)), float(num(2)), float(num(3)), float(num(4)), button);
  }
  if (a == "open") {
    if (!viewer_.openScene(w[1])) log("status: " + viewer_.status());
    return std::nullopt;
  }
  if (a == "save") {
    Status st = w.size() == 2 ? doc.saveAs(w[1]) : doc.save();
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
    if (!devices.pressKey(viewer_, *hid::parseKeyChord(w[1])))
      return ActionError{"press: " + w[1] + " is not in the keymap"};
    return statusAfter(failed(drawFrame(0.0)));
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
