// mimic scene check SCENE [--json]: loads and validates a scene file (docs/scenes.md) against
// its face's mask and prints a summary. A bad scene exits 2 with every problem, one line each,
// as "<file>: <JSON pointer>: <problem>"; an unreadable scene, mask or missing face file exits 1.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "mimic/anim/scene.h"
#include "mimic/mask/mask_io.h"
#include "mimic/util/atomic_file.h"

namespace mimic::app {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;
constexpr const char* kCmd = "scene check";

// Every line of a multi-line error, each as its own "mimic scene check: ..." line.
int failAll(const std::string& message, int code) {
  std::istringstream lines(message);
  std::string line;
  while (std::getline(lines, line)) fail(kCmd, line, code);
  return code;
}

struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
};

// The values a channel takes on the frames of the shot (at most 100000 sampled evenly).
Range frameRange(const Scene& s, const Curve& c) {
  Range r;
  const long long frames = (long long)s.frameEnd - s.frameStart + 1;
  const long long step = std::max(1LL, frames / 100000);
  for (long long f = s.frameStart; f <= s.frameEnd; f += step) {
    const double v = evaluateCurve(c, s.frameTime(int(f)));
    r.min = std::min(r.min, v);
    r.max = std::max(r.max, v);
  }
  return r;
}

Json summary(const std::string& file, const Scene& s, const WrinkleMask& mask) {
  Json face = {{"mask", s.face.mask.empty() ? "built-in" : s.face.mask.string()},
               {"mask_name", mask.name},
               {"wrinkles", mask.wrinkles.size()},
               {"actions", mask.actions.size()}};
  if (!s.face.mesh.empty()) face["mesh"] = s.face.mesh.string();
  if (!s.face.landmarks.empty()) face["landmarks"] = s.face.landmarks.string();
  Json channels = Json::array();
  for (const Channel& ch : s.channels) {
    const Range r = frameRange(s, ch.curve);
    channels.push_back({{"target", toString(ch.target)},
                        {"keys", ch.curve.keys.size()},
                        {"start", ch.curve.keys.front().time},
                        {"end", ch.curve.keys.back().time},
                        {"extrapolation", toString(ch.curve.extrapolation)},
                        {"min", r.min},
                        {"max", r.max}});
  }
  return {{"file", file},
          {"valid", true},
          {"fps", s.fps},
          {"frames", {s.frameStart, s.frameEnd}},
          {"duration", (s.frameEnd - s.frameStart + 1) / s.fps},
          {"face", face},
          {"skin", Json(skinJson(s.skin))},
          {"camera", Json(cameraJson(s.camera))},
          {"channels", channels}};
}

void printText(const Json& j) {
  std::cout << j["file"].get<std::string>() << ": scene, " << j["fps"].get<double>()
            << " fps, frames " << j["frames"][0] << ".." << j["frames"][1] << " ("
            << j["duration"].get<double>() << " s)\n";
  const Json& f = j["face"];
  std::cout << "  face: mask " << f["mask"].get<std::string>() << " ("
            << f["mask_name"].get<std::string>() << ", " << f["wrinkles"] << " wrinkles, "
            << f["actions"] << " actions)";
  if (f.contains("mesh")) std::cout << ", mesh " << f["mesh"].get<std::string>();
  if (f.contains("landmarks")) std::cout << ", landmarks " << f["landmarks"].get<std::string>();
  const Json& k = j["skin"];
  std::cout << "\n  skin: edge k " << k["edge_stiffness"].get<double>() << ", bend k "
            << k["bend_stiffness"].get<double>() << ", mass " << k["vertex_mass"].get<double>()
            << " g, damping " << k["damping"].get<double>() << ", rest k "
            << k["rest_stiffness"].get<double>() << "; age " << k["age"].get<double>() << " (AGE0 "
            << k["age0"].get<double>() << ", AGE_MAX " << k["age_max"].get<double>() << ", DIL_MAX "
            << k["dil_max"].get<double>() << ")\n";
  const Json& c = j["camera"];
  std::cout << "  camera: yaw " << c["yaw"].get<double>() << ", pitch " << c["pitch"].get<double>()
            << ", distance " << (c["distance"].is_string() ? "auto" : c["distance"].dump())
            << ", fov " << c["fov"].get<double>() << "\n";
  std::cout << "  channels (" << j["channels"].size() << "):\n";
  for (const Json& ch : j["channels"])
    std::cout << "    " << ch["target"].get<std::string>() << "  " << ch["keys"] << " keys, "
              << ch["start"].get<double>() << ".." << ch["end"].get<double>() << " s, "
              << ch["extrapolation"].get<std::string>() << "; over the frames "
              << ch["min"].get<double>() << ".." << ch["max"].get<double>() << "\n";
}

int badScene(const std::string& file, const std::string& message, bool json) {
  if (json) {
    Json errors = Json::array();
    std::istringstream lines(message);
    std::string line;
    while (std::getline(lines, line)) errors.push_back(line);
    std::cout << Json{{"file", file}, {"valid", false}, {"errors", errors}}.dump(2) << "\n";
  }
  return failAll(message, kExitUsage);
}

int runCheck(const std::string& file, bool json) {
  Expected<std::string> text = readFile(file);
  if (!text) return fail(kCmd, text.error().message);
  Expected<Scene> scene = parseScene(*text, file, fs::path(file).parent_path());
  if (!scene) return badScene(file, scene.error().message, json);
  for (auto [p, key] :
       {std::pair{&scene->face.mesh, "mesh"}, {&scene->face.landmarks, "landmarks"}})
    if (!p->empty() && !fs::exists(*p))
      return fail(kCmd, file + ": /face/" + key + ": " + p->string() + " does not exist");
  WrinkleMask loaded;
  if (!scene->face.mask.empty()) {
    Expected<WrinkleMask> m = loadMask(scene->face.mask);
    if (!m) return fail(kCmd, file + ": /face/mask: " + m.error().message);
    loaded = std::move(m).value();
  }
  const WrinkleMask& mask = scene->face.mask.empty() ? referenceMask() : loaded;
  if (Status st = validateSceneTargets(*scene, mask.actionIds(), mask.wrinkleIds(), file); !st)
    return badScene(file, st.error().message, json);
  const Json j = summary(file, *scene, mask);
  if (json)
    std::cout << j.dump(2) << "\n";
  else
    printText(j);
  return kExitOk;
}

}  // namespace

void addSceneCommand(CLI::App& app, CommandList& commands) {
  struct Opts {
    std::string file;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* scene = app.add_subcommand("scene", "Work with scene files (.mimic)");
  scene->require_subcommand(1);
  CLI::App* check = scene->add_subcommand(
      "check", "Validate a scene against its face's mask and summarise it (exit 2 if bad)");
  check->add_option("SCENE", o->file, "scene file (.mimic)")->required();
  check->add_flag("--json", o->json, "print JSON (also for a bad scene: its errors)");
  commands.push_back({check, [o]() { return runCheck(o->file, o->json); }});
}

}  // namespace mimic::app
