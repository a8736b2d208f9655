#pragma once
// Viewer scripts: `mimic view SCENE --script FILE` runs a list of UI-level actions on the
// offscreen viewer and exits, for tests and for the documentation's screenshots. The format
// (docs/viewer.md lists every action) is one action per line, words separated by blanks, a word
// with blanks in double quotes, `#` to the end of a line a comment:
//
//   preset surprise        # the Actions panel's preset button
//   slider zygomatic_major_l 0.8 linked
//   settle                 # the skin comes to rest under the pose
//   screenshot out/surprise.png
//
// Contract. parseScript() checks every line before anything runs (the action's name, its number
// of words, numbers, channel targets) and reports the first bad line as
// "<file>:<line>: <problem>". runScript() runs the actions in order on an OffscreenViewer;
// frames advance the skin by a fixed step (ScriptOptions::frameTime), so a script gives the
// same pictures on every run. The first action that fails stops the script with
// "<file>:<line>: <action>: <problem>"; `badInput` tells an edit the document refused (an
// unknown action, a value out of range: the script's fault) from a failure to write a file or
// to draw. `open` behaves as File > Open does: a bad scene goes to the status line (and to
// `log`) and the script carries on.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mimic/util/expected.h"
#include "mimic/viewer/viewer_host.h"

namespace mimic {

struct ScriptLine {
  int line = 0;  // 1-based
  std::vector<std::string> words;
};

struct Script {
  std::string name;  // for messages: the file
  std::vector<ScriptLine> lines;
};

Expected<Script> parseScript(const std::string& text, const std::string& name);
Expected<Script> loadScript(const std::filesystem::path& path);

struct ScriptOptions {
  double frameTime = 1.0 / 60.0;  // seconds of real time per `frames` frame, > 0
  // Receives one line per file written and per status message.
  std::function<void(const std::string&)> log;
};

struct ScriptSummary {
  bool ok = true;
  bool badInput = false;  // the failure was the script's content, not I/O or drawing
  std::string message;
  int framesDrawn = 0;
  int screenshots = 0;
};

ScriptSummary runScript(const Script& script, OffscreenViewer& host,
                        const ScriptOptions& options = {});

// The actions parseScript accepts, with their arguments, one per line (for --help and docs).
std::string scriptActionSummary();

}  // namespace mimic
