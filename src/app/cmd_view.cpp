// mimic view [SCENE] [--script FILE]: the interactive viewer (a GLFW window), or with --script
// the same viewer offscreen (EGL, no display needed) running a list of UI-level actions.
// Exit codes: 0 ok; 1 no window or no GL context, a file that could not be written; 2 a bad
// scene or script (the message names the file and the line).
#include <iostream>
#include <memory>
#include <regex>
#include <string>

#include "command.h"
#ifdef MIMIC_HAVE_VIEWER
#include "mimic/mask/mask_io.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"
#endif

namespace mimic::app {
namespace {

constexpr const char* kName = "view";

struct ViewOpts {
  std::string scene, script, size;
  int samples = 4;
  double frameTime = 1.0 / 60.0;
  bool noHid = false;
  std::vector<std::string> profiles;
  std::string userProfiles, keymap;
  double autosave = 60.0;
};

#ifdef MIMIC_HAVE_VIEWER

bool parseSize(const std::string& text, int* w, int* h) {
  static const std::regex pattern("([0-9]{1,5})[xX]([0-9]{1,5})");
  std::smatch m;
  if (!std::regex_match(text, m, pattern)) return false;
  *w = std::stoi(m[1]);
  *h = std::stoi(m[2]);
  return true;
}

Expected<ViewerDocument> openDocument(const std::string& scene) {
  if (!scene.empty()) return ViewerDocument::open(scene);
  return ViewerDocument::create(Scene{}, referenceMask());
}

int runView(const ViewOpts& o) {
  const bool scripted = !o.script.empty();
  int width = scripted ? 1280 : 1600, height = scripted ? 800 : 960;
  if (!o.size.empty() && !parseSize(o.size, &width, &height))
    return fail(kName, "--size '" + o.size + "': expected WIDTHxHEIGHT", kExitUsage);
  ViewerOptions viewerOptions;
  viewerOptions.samples = o.samples;
  // Scripts never open real devices: a knob on the desk must not change a test's pictures.
  viewerOptions.devices.liveDevices = !scripted && !o.noHid;
  for (const std::string& p : o.profiles) viewerOptions.devices.profileFolders.push_back(p);
  if (!o.userProfiles.empty()) viewerOptions.devices.userFolder = o.userProfiles;
  if (!o.keymap.empty()) viewerOptions.devices.keymapFile = o.keymap;
  viewerOptions.autosaveSeconds = o.autosave;
  // Check the script before opening anything, so a typo costs no start-up.
  Expected<Script> script = Script{};
  if (scripted) {
    script = loadScript(o.script);
    if (!script) return fail(kName, script.error().message, kExitUsage);
  }
  Expected<ViewerDocument> doc = openDocument(o.scene);
  if (!doc) return fail(kName, doc.error().message, kExitUsage);

  if (!scripted) {
    WindowOptions w;
    w.width = width;
    w.height = height;
    w.viewer = viewerOptions;
    if (Status st = runViewerWindow(std::move(*doc), w); !st)
      return fail(kName, st.error().message);
    return kExitOk;
  }
  Expected<std::unique_ptr<OffscreenViewer>> host =
      OffscreenViewer::create(std::move(*doc), width, height, viewerOptions);
  if (!host) {
    const bool badSize = width < 320 || height < 240 || width > 8192 || height > 8192;
    return fail(kName, host.error().message, badSize ? kExitUsage : kExitFailure);
  }
  ScriptOptions so;
  so.frameTime = o.frameTime;
  so.log = [](const std::string& line) { std::cout << line << '\n'; };
  const ScriptSummary summary = runScript(*script, **host, so);
  if (!summary.ok)
    return fail(kName, summary.message, summary.badInput ? kExitUsage : kExitFailure);
  std::cout << o.script << ": " << script->lines.size() << " actions, " << summary.framesDrawn
            << " frames, " << summary.screenshots << " screenshots\n";
  return kExitOk;
}

#else

int runView(const ViewOpts&) {
  return fail(kName, "this build has no viewer (built without OpenGL, GLFW or Dear ImGui)");
}

#endif

}  // namespace

void addViewCommand(CLI::App& app, CommandList& commands) {
  auto o = std::make_shared<ViewOpts>();
  CLI::App* sub = app.add_subcommand("view",
                                     "The interactive viewer (or, with --script, "
                                     "the same viewer offscreen running UI actions)");
  sub->add_option("scene", o->scene, "scene file (.mimic); default: the reference face");
  sub->add_option("--script", o->script,
                  "run these UI actions offscreen and exit (see docs/viewer.md)");
  sub->add_option("--size", o->size,
                  "window size WIDTHxHEIGHT (default 1600x960; scripts "
                  "1280x800)");
  sub->add_option("--samples", o->samples, "viewport multisampling")->check(CLI::Range(1, 16));
  sub->add_option("--frame-time", o->frameTime, "seconds per frame of a script's `frames`")
      ->check(CLI::Range(1e-4, 1.0));
  sub->add_flag("--no-hid", o->noHid, "do not open HID devices (the virtual dial box stays)");
  sub->add_option("--profiles", o->profiles,
                  "HID profile folder, repeatable, searched in order (default: data/devices, "
                  "then the user's folder)");
  sub->add_option("--user-profiles", o->userProfiles,
                  "where learn mode saves profiles (default ~/.config/mimic/devices)");
  sub->add_option("--keymap", o->keymap,
                  "keyboard shortcuts over the defaults (default ~/.config/mimic/keymap.json)");
  sub->add_option("--autosave", o->autosave,
                  "seconds between autosaves of unsaved changes (0: never; default 60)")
      ->check(CLI::Range(0.0, 1e6));
#ifdef MIMIC_HAVE_VIEWER
  sub->footer("Script actions:\n" + scriptActionSummary());
#endif
  commands.push_back({sub, [o] { return runView(*o); }});
}

}  // namespace mimic::app
