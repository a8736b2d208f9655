#include "mimic/anim/scene.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <set>

#include <nlohmann/json.hpp>

#include "mimic/util/atomic_file.h"
#include "mimic/util/json_reader.h"

namespace mimic {

namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;
using P = JsonReader;  // for P::path

constexpr double kMaxStiffness = 1e9;  // the spring solver's bounds
constexpr double kMinMass = 1e-6, kMaxMass = 1e6;
constexpr double kMaxFps = 1000.0;
constexpr int kMaxFrame = 10000000;

std::string num(double v) {
  return Json(v).dump();
}

// ---------------------------------------------------------------- value checks (shared)

void checkRange(JsonReader& r, const std::string& at, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    r.fail(at, "must be in [" + num(lo) + ", " + num(hi) + "], not " + num(v));
}

void checkLight(JsonReader& r, const std::string& at, const SceneLight& l) {
  const glm::dvec3& d = l.direction;
  if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z) ||
      (d.x == 0.0 && d.y == 0.0 && d.z == 0.0))
    r.fail(P::path(at, "direction"), "must be a finite, non-zero vector");
  checkRange(r, P::path(at, "intensity"), l.intensity, 0.0, 1e6);
}

void checkTarget(JsonReader& r, const std::string& at, const ChannelTarget& t) {
  if ((t.kind == ChannelKind::Age) != t.id.empty())
    r.fail(at, t.kind == ChannelKind::Age ? "age takes no id" : "needs an id after the colon");
}

// Keys of one channel. `timesReadable` false: some key's time failed to parse, so order
// checks would only repeat that error.
void checkCurve(JsonReader& r, const std::string& at, const Channel& ch, bool timesReadable) {
  const std::string keysAt = P::path(at, "keys");
  if (ch.curve.keys.empty()) r.fail(keysAt, "must have at least one key");
  const bool nonNegative = ch.target.kind != ChannelKind::Action;
  for (size_t i = 0; i < ch.curve.keys.size(); ++i) {
    const Key& k = ch.curve.keys[i];
    const std::string kAt = P::path(keysAt, i);
    if (!std::isfinite(k.time)) r.fail(P::path(kAt, "t"), "must be finite");
    if (!std::isfinite(k.value))
      r.fail(P::path(kAt, "v"), "must be finite");
    else if (nonNegative && k.value < 0.0)
      r.fail(P::path(kAt, "v"), std::string("must be >= 0 for ") +
                                    (ch.target.kind == ChannelKind::Age ? "age" : "an emphasis") +
                                    ", not " + num(k.value));
    for (HandleSide side : {HandleSide::Left, HandleSide::Right}) {
      const bool left = side == HandleSide::Left;
      const std::string hAt = P::path(kAt, left ? "left" : "right");
      const glm::dvec2& h = k.handle(side);
      if (!std::isfinite(h.x) || !std::isfinite(h.y))
        r.fail(hAt, "must be finite");
      else if (std::isfinite(k.time) && (left ? h.x > k.time : h.x < k.time))
        r.fail(hAt, std::string("must not be ") + (left ? "later" : "earlier") +
                        " than its key (t = " + num(k.time) + "), not at t = " + num(h.x));
    }
    if (timesReadable && i > 0) {
      const double prev = ch.curve.keys[i - 1].time;
      if (k.time == prev)
        r.fail(P::path(kAt, "t"),
               "duplicates the time of key " + std::to_string(i - 1) + " (t = " + num(prev) + ")");
      else if (!(k.time > prev))
        r.fail(P::path(kAt, "t"), "must be later than key " + std::to_string(i - 1) +
                                      " (t = " + num(prev) + "), not " + num(k.time));
    }
  }
}

void checkScene(JsonReader& r, const Scene& s, const std::vector<bool>& timesReadable) {
  const SkinParameters& k = s.skin;
  checkRange(r, "/skin/edge_stiffness", k.edgeStiffness, 0.0, kMaxStiffness);
  checkRange(r, "/skin/bend_stiffness", k.bendStiffness, 0.0, kMaxStiffness);
  checkRange(r, "/skin/vertex_mass", k.vertexMass, kMinMass, kMaxMass);
  checkRange(r, "/skin/damping", k.damping, 0.0, kMaxStiffness);
  checkRange(r, "/skin/rest_stiffness", k.restStiffness, 0.0, kMaxStiffness);
  checkRange(r, "/skin/age0", k.age0, 0.0, 1000.0);
  checkRange(r, "/skin/age_max", k.ageMax, 0.0, 1000.0);
  if (std::isfinite(k.age0) && std::isfinite(k.ageMax) && !(k.ageMax > k.age0))
    r.fail("/skin/age_max",
           "must be greater than age0 (" + num(k.age0) + "), not " + num(k.ageMax));
  checkRange(r, "/skin/dil_max", k.dilMax, 0.0, 100.0);
  checkRange(r, "/skin/age", k.age, 0.0, 1000.0);

  const SceneCamera& c = s.camera;
  checkRange(r, "/camera/yaw", c.yawDegrees, -360.0, 360.0);
  checkRange(r, "/camera/pitch", c.pitchDegrees, -90.0, 90.0);
  if (!c.autoFrame && !(std::isfinite(c.distance) && c.distance > 0.0 && c.distance <= 1e6))
    r.fail("/camera/distance",
           "must be \"auto\" or a distance in (0, 1e6] mm, not " + num(c.distance));
  if (!(std::isfinite(c.fovYDegrees) && c.fovYDegrees > 0.0 && c.fovYDegrees < 180.0))
    r.fail("/camera/fov", "must be in (0, 180) degrees, not " + num(c.fovYDegrees));

  checkLight(r, "/lights/key", s.lights.key);
  checkLight(r, "/lights/fill", s.lights.fill);

  if (!(std::isfinite(s.fps) && s.fps > 0.0 && s.fps <= kMaxFps))
    r.fail("/fps", "must be in (0, " + num(kMaxFps) + "], not " + num(s.fps));
  if (std::llabs(s.frameStart) > kMaxFrame || std::llabs(s.frameEnd) > kMaxFrame)
    r.fail("/frames", "frames must be in [-1e7, 1e7]");
  else if (s.frameStart > s.frameEnd)
    r.fail("/frames", "the first frame (" + std::to_string(s.frameStart) +
                          ") must not be after the last (" + std::to_string(s.frameEnd) + ")");

  for (size_t i = 0; i < s.channels.size(); ++i) {
    const std::string at = P::path("/channels", i);
    const Channel& ch = s.channels[i];
    checkTarget(r, P::path(at, "target"), ch.target);
    for (size_t j = 0; j < i; ++j) {
      if (s.channels[j].target == ch.target) {
        r.fail(P::path(at, "target"), "\"" + toString(ch.target) +
                                          "\" is already animated by /channels/" +
                                          std::to_string(j));
        break;
      }
    }
    checkCurve(r, at, ch, i < timesReadable.size() ? timesReadable[i] : true);
  }
}

// ---------------------------------------------------------------- reading

// Unknown members are typos far more often than extensions (versions cover those).
void checkMembers(JsonReader& r, const Json& obj, const std::string& at,
                  std::initializer_list<const char*> allowed) {
  if (!obj.is_object()) return;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const bool known =
        std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return it.key() == a; });
    if (!known) r.fail(P::path(at, it.key()), "is not a known member");
  }
}

fs::path resolvePath(JsonReader& r, const Json& face, const char* key, const fs::path& baseDir) {
  const std::string s = r.string(face, "/face", key, "", false);
  if (face.is_object() && face.contains(key) && face[key].is_string() && s.empty())
    r.fail(P::path("/face", key), "must not be empty");
  if (s.empty()) return {};
  const fs::path p(s);
  return (p.is_absolute() ? p : baseDir / p).lexically_normal();
}

void readFace(JsonReader& r, const Json& root, const fs::path& baseDir, SceneFace* face) {
  const Json* f = r.object(root, "", "face", false);
  if (!f) return;
  checkMembers(r, *f, "/face", {"mask", "mesh", "landmarks"});
  face->mask = resolvePath(r, *f, "mask", baseDir);
  face->mesh = resolvePath(r, *f, "mesh", baseDir);
  face->landmarks = resolvePath(r, *f, "landmarks", baseDir);
}

void readSkin(JsonReader& r, const Json& root, SkinParameters* k) {
  const Json* j = r.object(root, "", "skin", false);
  if (!j) return;
  checkMembers(r, *j, "/skin",
               {"edge_stiffness", "bend_stiffness", "vertex_mass", "damping", "rest_stiffness",
                "age0", "age_max", "dil_max", "age"});
  k->edgeStiffness = r.number(*j, "/skin", "edge_stiffness", k->edgeStiffness, false);
  k->bendStiffness = r.number(*j, "/skin", "bend_stiffness", k->bendStiffness, false);
  k->vertexMass = r.number(*j, "/skin", "vertex_mass", k->vertexMass, false);
  k->damping = r.number(*j, "/skin", "damping", k->damping, false);
  k->restStiffness = r.number(*j, "/skin", "rest_stiffness", k->restStiffness, false);
  k->age0 = r.number(*j, "/skin", "age0", k->age0, false);
  k->ageMax = r.number(*j, "/skin", "age_max", k->ageMax, false);
  k->dilMax = r.number(*j, "/skin", "dil_max", k->dilMax, false);
  k->age = r.number(*j, "/skin", "age", k->age, false);
}

void readCamera(JsonReader& r, const Json& root, SceneCamera* c) {
  const Json* j = r.object(root, "", "camera", false);
  if (!j) return;
  checkMembers(r, *j, "/camera", {"yaw", "pitch", "distance", "fov"});
  c->yawDegrees = r.number(*j, "/camera", "yaw", c->yawDegrees, false);
  c->pitchDegrees = r.number(*j, "/camera", "pitch", c->pitchDegrees, false);
  c->fovYDegrees = r.number(*j, "/camera", "fov", c->fovYDegrees, false);
  if (auto it = j->find("distance"); it != j->end()) {
    if (it->is_string() && it->get<std::string>() == "auto") {
      c->autoFrame = true;
    } else if (it->is_number()) {
      c->autoFrame = false;
      c->distance = r.number(*j, "/camera", "distance", c->distance);
    } else {
      r.fail("/camera/distance", "must be \"auto\" or a number (mm)");
    }
  }
}

void readLight(JsonReader& r, const Json& lights, const char* key, SceneLight* l) {
  const Json* j = r.object(lights, "/lights", key, false);
  if (!j) return;
  const std::string at = P::path("/lights", key);
  checkMembers(r, *j, at, {"direction", "intensity"});
  if (auto it = j->find("direction"); it != j->end()) {
    double d[3];
    if (r.vector(*it, P::path(at, "direction"), 3, d)) l->direction = {d[0], d[1], d[2]};
  }
  l->intensity = r.number(*j, at, "intensity", l->intensity, false);
}

void readFrames(JsonReader& r, const Json& root, Scene* s) {
  auto it = root.find("frames");
  if (it == root.end()) return;
  if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number_integer() ||
      !(*it)[1].is_number_integer()) {
    r.fail("/frames", "must be [first, last], two integers");
    return;
  }
  // Compared as doubles: an unsigned 2^63 read as long long would wrap.
  const double a = (*it)[0].get<double>(), b = (*it)[1].get<double>();
  if (std::abs(a) > kMaxFrame || std::abs(b) > kMaxFrame) {
    r.fail("/frames", "frames must be in [-1e7, 1e7]");
    return;
  }
  s->frameStart = int((*it)[0].get<long long>());
  s->frameEnd = int((*it)[1].get<long long>());
}

void readHandleTypes(JsonReader& r, const Json& k, const std::string& at, Key* key) {
  auto it = k.find("handles");
  if (it == k.end()) return;
  const std::string hAt = P::path(at, "handles");
  const auto parse = [&](const Json& v, const std::string& vAt, HandleType* out) {
    if (!v.is_string()) {
      r.fail(vAt, "must be a handle type string");
      return;
    }
    if (auto t = handleTypeFromString(v.get<std::string>()))
      *out = *t;
    else
      r.fail(vAt, "\"" + v.get<std::string>() +
                      "\" is not a handle type (free, aligned, vector, auto, auto-clamped)");
  };
  if (it->is_string()) {
    parse(*it, hAt, &key->leftType);
    key->rightType = key->leftType;
  } else if (it->is_array() && it->size() == 2) {
    parse((*it)[0], P::path(hAt, 0), &key->leftType);
    parse((*it)[1], P::path(hAt, 1), &key->rightType);
  } else {
    r.fail(hAt, "must be a handle type or [left type, right type]");
  }
}

// Returns false when the key's time could not be read.
bool readKey(JsonReader& r, const Json& k, const std::string& at, Key* key) {
  if (!k.is_object()) {
    r.fail(at, "must be an object {\"t\": seconds, \"v\": value, ...}");
    return false;
  }
  checkMembers(r, k, at, {"t", "v", "interpolation", "handles", "left", "right"});
  const size_t before = r.errors().size();
  key->time = r.number(k, at, "t", 0.0);
  const bool timeOk = r.errors().size() == before;
  key->value = r.number(k, at, "v", 0.0);
  const std::string ip = r.string(k, at, "interpolation", "bezier", false);
  if (auto m = interpolationFromString(ip))
    key->interpolation = *m;
  else
    r.fail(P::path(at, "interpolation"),
           "\"" + ip + "\" is not an interpolation (constant, linear, bezier)");
  readHandleTypes(r, k, at, key);
  // Stored sides start at the key; derived ones are recomputed after loading anyway.
  key->left = key->right = {key->time, key->value};
  for (HandleSide side : {HandleSide::Left, HandleSide::Right}) {
    const char* name = side == HandleSide::Left ? "left" : "right";
    auto it = k.find(name);
    if (it == k.end()) {
      if (!isDerived(key->type(side)))
        r.fail(P::path(at, name), std::string("is missing (the ") + name + " handle is " +
                                      toString(key->type(side)) + ")");
      continue;
    }
    double tv[2];
    if (r.vector(*it, P::path(at, name), 2, tv) && !isDerived(key->type(side)))
      key->handle(side) = {tv[0], tv[1]};
  }
  return timeOk;
}

void readChannels(JsonReader& r, const Json& root, Scene* s, std::vector<bool>* timesReadable) {
  const Json* chs = r.array(root, "", "channels", false);
  if (!chs) return;
  for (size_t i = 0; i < chs->size(); ++i) {
    const Json& j = (*chs)[i];
    const std::string at = P::path("/channels", i);
    Channel ch;
    bool readable = true;
    if (!j.is_object()) {
      r.fail(at, "must be an object {\"target\": ..., \"keys\": [...]}");
      continue;
    }
    checkMembers(r, j, at, {"target", "keys", "extrapolation"});
    const std::string target = r.string(j, at, "target", "age");
    if (auto t = channelTargetFromString(target))
      ch.target = *t;
    else if (j.contains("target") && j["target"].is_string())
      r.fail(P::path(at, "target"), "\"" + target +
                                        "\" is not a target (\"action:<id>\", \"age\" or "
                                        "\"emphasis:<wrinkle id>\")");
    const std::string ex = r.string(j, at, "extrapolation", "constant", false);
    if (auto e = extrapolationFromString(ex))
      ch.curve.extrapolation = *e;
    else
      r.fail(P::path(at, "extrapolation"),
             "\"" + ex + "\" is not an extrapolation (constant, linear, cyclic)");
    if (const Json* keys = r.array(j, at, "keys")) {
      for (size_t k = 0; k < keys->size(); ++k) {
        Key key;
        readable &= readKey(r, (*keys)[k], P::path(P::path(at, "keys"), k), &key);
        ch.curve.keys.push_back(key);
      }
    } else {
      readable = false;
    }
    s->channels.push_back(std::move(ch));
    timesReadable->push_back(readable);
  }
}

// ---------------------------------------------------------------- writing

using Ordered = nlohmann::ordered_json;

std::string relativePath(const fs::path& p, const fs::path& baseDir) {
  fs::path a = p, b = baseDir.empty() ? fs::path(".") : baseDir;
  if (a.is_absolute() != b.is_absolute()) {
    std::error_code ec;
    a = fs::absolute(a, ec);
    b = fs::absolute(b, ec);
  }
  const fs::path rel = a.lexically_normal().lexically_relative(b.lexically_normal());
  return (rel.empty() ? p : rel).generic_string();
}

Ordered keyJson(const Key& k) {
  Ordered j;
  j["t"] = k.time;
  j["v"] = k.value;
  if (k.interpolation != Interpolation::Bezier) j["interpolation"] = toString(k.interpolation);
  if (k.leftType != HandleType::AutoClamped || k.rightType != HandleType::AutoClamped) {
    if (k.leftType == k.rightType)
      j["handles"] = toString(k.leftType);
    else
      j["handles"] = {toString(k.leftType), toString(k.rightType)};
  }
  if (!isDerived(k.leftType)) j["left"] = {k.left.x, k.left.y};
  if (!isDerived(k.rightType)) j["right"] = {k.right.x, k.right.y};
  return j;
}

Ordered lightJson(const SceneLight& l) {
  return {{"direction", {l.direction.x, l.direction.y, l.direction.z}}, {"intensity", l.intensity}};
}

}  // namespace

std::string toString(const ChannelTarget& t) {
  switch (t.kind) {
    case ChannelKind::Action:
      return "action:" + t.id;
    case ChannelKind::Age:
      return "age";
    case ChannelKind::Emphasis:
      return "emphasis:" + t.id;
  }
  return "age";
}

std::optional<ChannelTarget> channelTargetFromString(const std::string& s) {
  if (s == "age") return ChannelTarget{ChannelKind::Age, ""};
  for (auto [prefix, kind] :
       {std::pair{"action:", ChannelKind::Action}, std::pair{"emphasis:", ChannelKind::Emphasis}}) {
    const std::string pre = prefix;
    if (s.size() > pre.size() && s.compare(0, pre.size(), pre) == 0)
      return ChannelTarget{kind, s.substr(pre.size())};
  }
  return std::nullopt;
}

SpringModelOptions springModelOptions(const SkinParameters& skin) {
  SpringModelOptions o;
  o.edgeStiffness = float(skin.edgeStiffness);
  o.bendStiffness = float(skin.bendStiffness);
  o.vertexMass = float(skin.vertexMass);
  return o;
}

SpringSolverOptions springSolverOptions(const SkinParameters& skin) {
  SpringSolverOptions o;
  o.damping = float(skin.damping);
  o.restStiffness = float(skin.restStiffness);
  return o;
}

SkinAgeParameters skinAgeParameters(const SkinParameters& skin) {
  SkinAgeParameters p;
  p.age0 = skin.age0;
  p.ageMax = skin.ageMax;
  p.dilMax = skin.dilMax;
  return p;
}

const Channel* Scene::findChannel(const ChannelTarget& target) const {
  for (const Channel& c : channels)
    if (c.target == target) return &c;
  return nullptr;
}

Status validateScene(const Scene& scene) {
  JsonReader r("scene");
  checkScene(r, scene, {});
  if (!r.ok()) return r.summary();
  return {};
}

Expected<Scene> parseScene(const std::string& text, const std::string& sourceName,
                           const fs::path& baseDir) {
  JsonReader r(sourceName);
  Expected<Json> parsed = r.parse(text);
  if (!parsed) return parsed.error();
  const Json& root = *parsed;
  if (!root.is_object()) return Error{sourceName + ": the top level must be a JSON object"};
  if (Status st = r.checkFormat(root, "mimic-scene", kSceneFormatVersion, "a Mimic scene"); !st)
    return st.error();
  if (!r.ok()) return r.summary();
  checkMembers(
      r, root, "",
      {"format", "version", "face", "skin", "camera", "lights", "fps", "frames", "channels"});
  Scene scene;
  readFace(r, root, baseDir, &scene.face);
  readSkin(r, root, &scene.skin);
  readCamera(r, root, &scene.camera);
  if (const Json* lights = r.object(root, "", "lights", false)) {
    checkMembers(r, *lights, "/lights", {"key", "fill"});
    readLight(r, *lights, "key", &scene.lights.key);
    readLight(r, *lights, "fill", &scene.lights.fill);
  }
  scene.fps = r.number(root, "", "fps", scene.fps, false);
  readFrames(r, root, &scene);
  std::vector<bool> timesReadable;
  readChannels(r, root, &scene, &timesReadable);
  checkScene(r, scene, timesReadable);
  if (!r.ok()) return r.summary();
  for (Channel& ch : scene.channels) updateDerivedHandles(ch.curve);
  return scene;
}

Expected<Scene> loadScene(const fs::path& path) {
  Expected<std::string> text = readFile(path);
  if (!text) return text.error();
  return parseScene(*text, path.string(), path.parent_path());
}

Ordered skinJson(const SkinParameters& k) {
  return {{"edge_stiffness", k.edgeStiffness},
          {"bend_stiffness", k.bendStiffness},
          {"vertex_mass", k.vertexMass},
          {"damping", k.damping},
          {"rest_stiffness", k.restStiffness},
          {"age0", k.age0},
          {"age_max", k.ageMax},
          {"dil_max", k.dilMax},
          {"age", k.age}};
}

Ordered cameraJson(const SceneCamera& c) {
  Ordered camera = {{"yaw", c.yawDegrees}, {"pitch", c.pitchDegrees}};
  if (c.autoFrame)
    camera["distance"] = "auto";
  else
    camera["distance"] = c.distance;
  camera["fov"] = c.fovYDegrees;
  return camera;
}

std::string serializeScene(const Scene& s, const fs::path& baseDir) {
  // Members are written one per line, keys one per line: diffable and still compact.
  Ordered face = Ordered::object();
  if (!s.face.mask.empty()) face["mask"] = relativePath(s.face.mask, baseDir);
  if (!s.face.mesh.empty()) face["mesh"] = relativePath(s.face.mesh, baseDir);
  if (!s.face.landmarks.empty()) face["landmarks"] = relativePath(s.face.landmarks, baseDir);
  const Ordered skin = skinJson(s.skin);
  const Ordered camera = cameraJson(s.camera);
  const Ordered lights = {{"key", lightJson(s.lights.key)}, {"fill", lightJson(s.lights.fill)}};

  std::string out = "{\n";
  out += "  \"format\": \"mimic-scene\",\n";
  out += "  \"version\": " + std::to_string(kSceneFormatVersion) + ",\n";
  out += "  \"face\": " + face.dump() + ",\n";
  out += "  \"skin\": " + skin.dump() + ",\n";
  out += "  \"camera\": " + camera.dump() + ",\n";
  out += "  \"lights\": " + lights.dump() + ",\n";
  out += "  \"fps\": " + Ordered(s.fps).dump() + ",\n";
  out +=
      "  \"frames\": [" + std::to_string(s.frameStart) + ", " + std::to_string(s.frameEnd) + "],\n";
  out += "  \"channels\": [";
  for (size_t i = 0; i < s.channels.size(); ++i) {
    const Channel& ch = s.channels[i];
    out += i ? ",\n" : "\n";
    out += "    {\"target\": " + Ordered(toString(ch.target)).dump() +
           ", \"extrapolation\": " + Ordered(toString(ch.curve.extrapolation)).dump() +
           ", \"keys\": [";
    for (size_t j = 0; j < ch.curve.keys.size(); ++j)
      out += (j ? ",\n      " : "\n      ") + keyJson(ch.curve.keys[j]).dump();
    out += "\n    ]}";
  }
  out += s.channels.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

Status saveScene(const fs::path& path, const Scene& scene) {
  if (Status st = validateScene(scene); !st) return withContext(st.error(), path.string());
  return writeFileAtomically(path, serializeScene(scene, path.parent_path()));
}

Status validateSceneTargets(const Scene& scene, const std::vector<std::string>& actionIds,
                            const std::vector<std::string>& wrinkleIds,
                            const std::string& sourceName) {
  const std::set<std::string> actions(actionIds.begin(), actionIds.end());
  const std::set<std::string> wrinkles(wrinkleIds.begin(), wrinkleIds.end());
  JsonReader r(sourceName);
  for (size_t i = 0; i < scene.channels.size(); ++i) {
    const ChannelTarget& t = scene.channels[i].target;
    const std::string at = P::path(P::path("/channels", i), "target");
    if (t.kind == ChannelKind::Action && !actions.count(t.id))
      r.fail(at, "\"" + t.id + "\" is not a facial action of the face's mask");
    if (t.kind == ChannelKind::Emphasis && !wrinkles.count(t.id))
      r.fail(at, "\"" + t.id + "\" is not a wrinkle of the face's mask");
  }
  if (!r.ok()) return r.summary();
  return {};
}

ChannelValues evaluateChannels(const Scene& scene, double time) {
  ChannelValues v;
  v.age = scene.skin.age;
  for (const Channel& ch : scene.channels) {
    const double x = evaluateCurve(ch.curve, time);
    switch (ch.target.kind) {
      case ChannelKind::Action:
        v.actions[ch.target.id] = x;
        break;
      case ChannelKind::Age:
        v.age = std::max(0.0, x);
        break;
      case ChannelKind::Emphasis:
        v.emphasis[ch.target.id] = std::max(0.0, x);
        break;
    }
  }
  return v;
}

}  // namespace mimic
