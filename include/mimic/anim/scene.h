#pragma once
// Scene: what one animation shot of Mimic holds, and its file (`.mimic`, JSON, format
// "mimic-scene", version 1; docs/scenes.md describes the layout).
//
// A scene names the face (the built-in reference face, or a wrinkle mask with optionally the
// scanned surface it was transferred to and its landmarks), the skin's elasticity and ageing
// parameters (paper eq. 9 and 10), the camera and the key and fill lights, the frame rate and
// frame range, and the animation channels of the paper's section 4 end / 5.3: one curve per
// facial action amplitude ("action:<id>"), for the face's age ("age", years) and per wrinkle
// emphasis ("emphasis:<wrinkle id>").
//
// Paths: in memory, face paths are as the process would open them (the scene directory joined
// with the file's relative path, lexically normalised); in the file, saveScene() writes them
// relative to the file's own directory, so a scene and its data move together.
//
// Loading validates everything and reports every problem, one per line, as
// "<file>: <JSON pointer>: <problem>" ("shot.mimic: /channels/3/keys/7/t: must be a number");
// an unknown format or version is refused alone with a message naming the file. Targets name
// actions and wrinkles of a mask, so they are checked separately against the caller's lists
// (validateSceneTargets). Saving is atomic, and loadScene(saveScene(s)) == s bit for bit
// (doubles are written in their shortest exactly-round-tripping form).
//
// Time: frame n is at time n / fps seconds. Units: mm, g, s, degrees, years.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "mimic/anim/curve.h"
#include "mimic/bulge/skin_age.h"
#include "mimic/sim/spring_solver.h"
#include "mimic/util/expected.h"

namespace mimic {

inline constexpr int kSceneFormatVersion = 1;

struct SceneFace {
  std::filesystem::path mask;       // empty: the built-in reference mask
  std::filesystem::path mesh;       // optional: the original scanned surface
  std::filesystem::path landmarks;  // optional: landmarks of that surface
  bool isDefault() const { return mask.empty() && mesh.empty() && landmarks.empty(); }
  bool operator==(const SceneFace&) const = default;
};

// Defaults are those of SpringModelOptions, SpringSolverOptions and SkinAgeParameters (the
// solver works in float; anim_scene_test checks that the two agree).
struct SkinParameters {
  double edgeStiffness = 200.0;  // g/s^2, >= 0
  double bendStiffness = 40.0;   // g/s^2, >= 0
  double vertexMass = 0.05;      // g, > 0
  double damping = 2.0;          // g/s, >= 0
  double restStiffness = 20.0;   // rest feedback k of F_r, g/s^2, >= 0
  double age0 = 35.0;            // AGE0, years
  double ageMax = 90.0;          // AGE_MAX, years, > age0
  double dilMax = 0.15;          // DIL_MAX, >= 0
  double age = 30.0;             // years, >= 0: the face's age where no "age" channel is keyed
  bool operator==(const SkinParameters&) const = default;
};

// The solver's and the age model's option structs for these parameters (the spring solver
// works in float; the other fields of those structs keep their defaults).
SpringModelOptions springModelOptions(const SkinParameters& skin);
SpringSolverOptions springSolverOptions(const SkinParameters& skin);
SkinAgeParameters skinAgeParameters(const SkinParameters& skin);

struct SceneCamera {
  double yawDegrees = 0.0;    // around +Y; 0 = in front (+Z), +90 = the subject's left (+X)
  double pitchDegrees = 0.0;  // [-90, 90], + raises the eye
  bool autoFrame = true;      // true: the whole face fills the view (distance is unused)
  double distance = 500.0;    // mm from the face's bounding-box centre, > 0
  double fovYDegrees = 30.0;  // full vertical field of view, (0, 180)
  bool operator==(const SceneCamera&) const = default;
};

struct SceneLight {
  glm::dvec3 direction{0.0, 0.0, 1.0};  // toward the light, camera space, need not be unit
  double intensity = 1.0;               // linear multiplier, >= 0
  bool operator==(const SceneLight&) const = default;
};

// Defaults are the renderer's studio rig (render_scene.h Lights).
struct SceneLights {
  SceneLight key{{-0.45, 0.7, 0.55}, 1.6};
  SceneLight fill{{0.75, 0.05, 0.65}, 0.3};
  bool operator==(const SceneLights&) const = default;
};

enum class ChannelKind { Action, Age, Emphasis };

struct ChannelTarget {
  ChannelKind kind = ChannelKind::Age;
  std::string id;  // action or wrinkle id; empty for age
  bool operator==(const ChannelTarget&) const = default;
};

// "action:<id>", "age", "emphasis:<id>".
std::string toString(const ChannelTarget& target);
std::optional<ChannelTarget> channelTargetFromString(const std::string& s);

struct Channel {
  ChannelTarget target;
  Curve curve;  // at least one key
  bool operator==(const Channel&) const = default;
};

struct Scene {
  SceneFace face;
  SkinParameters skin;
  SceneCamera camera;
  SceneLights lights;
  double fps = 24.0;  // > 0
  int frameStart = 1;
  int frameEnd = 120;             // >= frameStart
  std::vector<Channel> channels;  // at most one per target

  const Channel* findChannel(const ChannelTarget& target) const;
  double frameTime(int frame) const { return double(frame) / fps; }
  bool operator==(const Scene&) const = default;
};

// Structural checks of a scene built in memory (the loader checks the same, with paths):
// bounds, curves (validateCurve), one channel per target. Messages name the field.
Status validateScene(const Scene& scene);

// Parses scene JSON. `sourceName` prefixes messages; relative face paths resolve against
// `baseDir` (the scene file's directory). Auto, auto-clamped and vector handles are computed
// from the keys (updateDerivedHandles); every other number is kept exactly as written.
Expected<Scene> parseScene(const std::string& text, const std::string& sourceName,
                           const std::filesystem::path& baseDir);
Expected<Scene> loadScene(const std::filesystem::path& path);

// JSON text with face paths written relative to `baseDir`. Precondition: validateScene ok.
std::string serializeScene(const Scene& scene, const std::filesystem::path& baseDir);

// The scene file's "skin" and "camera" objects (also what `mimic scene check --json` prints).
nlohmann::ordered_json skinJson(const SkinParameters& skin);
nlohmann::ordered_json cameraJson(const SceneCamera& camera);
// Validates, then writes atomically; paths relative to the file's directory.
Status saveScene(const std::filesystem::path& path, const Scene& scene);

// Checks every channel target against the ids a mask defines; reports every unknown id as
// "/channels/<i>/target: ...". `sourceName` prefixes the messages.
Status validateSceneTargets(const Scene& scene, const std::vector<std::string>& actionIds,
                            const std::vector<std::string>& wrinkleIds,
                            const std::string& sourceName = "scene");

// All channels at one time. Keyed actions and emphases only (an action without a channel has
// amplitude 0, a wrinkle without one keeps its mask emphasis); age is the age channel's value
// or skin.age. Age and emphasis are clamped at 0 (a bezier may dip below its keys).
struct ChannelValues {
  double age = 0.0;
  std::map<std::string, double> actions;   // action id -> amplitude
  std::map<std::string, double> emphasis;  // wrinkle id -> emphasis factor
};
ChannelValues evaluateChannels(const Scene& scene, double time);

}  // namespace mimic
