// The scene file: exact round trip, path-qualified validation of bad files, relative paths,
// atomic saves, target checks and channel evaluation.
#include "mimic/anim/scene.h"

#include <unistd.h>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mimic/bulge/skin_age.h"
#include "mimic/sim/spring_solver.h"
#include "mimic/util/atomic_file.h"
#ifdef MIMIC_HAVE_RENDER
#include "mimic/render/render_scene.h"
#endif

namespace mimic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path scratchDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("mimic_anim_scene_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool sameBits(double a, double b) {
  return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b);
}

// Every double of the scene, in a fixed order, to compare bit patterns (== treats -0 == 0).
std::vector<double> allDoubles(const Scene& s) {
  const SkinParameters& k = s.skin;
  std::vector<double> d = {k.edgeStiffness,
                           k.bendStiffness,
                           k.vertexMass,
                           k.damping,
                           k.restStiffness,
                           k.age0,
                           k.ageMax,
                           k.dilMax,
                           k.age,
                           s.camera.yawDegrees,
                           s.camera.pitchDegrees,
                           s.camera.distance,
                           s.camera.fovYDegrees,
                           s.fps};
  for (const SceneLight* l : {&s.lights.key, &s.lights.fill}) {
    d.insert(d.end(), {l->direction.x, l->direction.y, l->direction.z, l->intensity});
  }
  for (const Channel& c : s.channels)
    for (const Key& key : c.curve.keys)
      d.insert(d.end(), {key.time, key.value, key.left.x, key.left.y, key.right.x, key.right.y});
  return d;
}

// A scene with awkward doubles and every kind of key.
Scene richScene(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s;
  s.skin.edgeStiffness = 123.456789012345678;
  s.skin.vertexMass = 0.1 + 0.2;  // 0.30000000000000004
  s.skin.dilMax = 1.0 / 3.0;
  s.camera.autoFrame = false;
  s.camera.distance = 612.5;
  s.camera.yawDegrees = -0.0;
  s.camera.fovYDegrees = 27.123456789;
  s.lights.key.direction = {std::nextafter(0.3, 1.0), 1e-300, -2.5};
  s.fps = 29.97;
  s.frameStart = -5;
  s.frameEnd = 1234;
  const HandleType types[] = {HandleType::Free, HandleType::Aligned, HandleType::Vector,
                              HandleType::Auto, HandleType::AutoClamped};
  const Interpolation modes[] = {Interpolation::Constant, Interpolation::Linear,
                                 Interpolation::Bezier};
  const char* ids[] = {"zygomatic_major_l", "frontalis_inner_r", "jaw_open"};
  for (int c = 0; c < 5; ++c) {
    Channel ch;
    if (c < 3)
      ch.target = {ChannelKind::Action, ids[c]};
    else if (c == 3)
      ch.target = {ChannelKind::Age, ""};
    else
      ch.target = {ChannelKind::Emphasis, "forehead_1"};
    ch.curve.extrapolation = Extrapolation(c % 3);
    double t = u(rng);
    for (int k = 0; k < 7; ++k) {
      Key key;
      t += 0.1 + std::abs(u(rng));
      key.time = t;
      key.value = c >= 3 ? 40.0 + 10.0 * u(rng) : u(rng) / 3.0;
      key.interpolation = modes[(k + c) % 3];
      key.leftType = types[(k + 2 * c) % 5];
      key.rightType = types[(3 * k + c) % 5];
      key.left = {t - std::abs(u(rng)) / 7.0, key.value + u(rng) / 9.0};
      key.right = {t + std::abs(u(rng)) / 7.0, key.value + u(rng) / 11.0};
      ch.curve.keys.push_back(key);
    }
    updateDerivedHandles(ch.curve);
    s.channels.push_back(ch);
  }
  return s;
}

TEST(AnimScene, DefaultsMatchTheSolverTheAgeModelAndTheRenderer) {
  const Scene s;
  const SpringModelOptions model;
  const SpringSolverOptions solver;
  const SkinAgeParameters age;
  EXPECT_EQ(float(s.skin.edgeStiffness), model.edgeStiffness);
  EXPECT_EQ(float(s.skin.bendStiffness), model.bendStiffness);
  EXPECT_EQ(float(s.skin.vertexMass), model.vertexMass);
  EXPECT_EQ(float(s.skin.damping), solver.damping);
  EXPECT_EQ(float(s.skin.restStiffness), solver.restStiffness);
  EXPECT_EQ(s.skin.age0, age.age0);
  EXPECT_EQ(s.skin.ageMax, age.ageMax);
  EXPECT_EQ(s.skin.dilMax, age.dilMax);
#ifdef MIMIC_HAVE_RENDER
  const Lights lights;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(float(s.lights.key.direction[i]), lights.key.direction[i]);
    EXPECT_EQ(float(s.lights.fill.direction[i]), lights.fill.direction[i]);
  }
  EXPECT_EQ(float(s.lights.key.intensity), lights.key.intensity);
  EXPECT_EQ(float(s.lights.fill.intensity), lights.fill.intensity);
#endif
  EXPECT_TRUE(validateScene(s).ok());
}

TEST(AnimScene, SkinParametersConvertToTheSolverOptions) {
  SkinParameters k;
  k.edgeStiffness = 321.5;
  k.bendStiffness = 12.25;
  k.vertexMass = 0.125;
  k.damping = 0.5;
  k.restStiffness = 7.0;
  k.age0 = 30;
  k.ageMax = 80;
  k.dilMax = 0.3;
  const SpringModelOptions m = springModelOptions(k);
  EXPECT_EQ(m.edgeStiffness, 321.5f);
  EXPECT_EQ(m.bendStiffness, 12.25f);
  EXPECT_EQ(m.vertexMass, 0.125f);
  EXPECT_TRUE(m.stiffnessScale.empty());
  const SpringSolverOptions o = springSolverOptions(k);
  EXPECT_EQ(o.damping, 0.5f);
  EXPECT_EQ(o.restStiffness, 7.0f);
  EXPECT_EQ(o.safety, SpringSolverOptions{}.safety);
  EXPECT_TRUE(o.validate().ok());
  const SkinAgeParameters a = skinAgeParameters(k);
  EXPECT_EQ(a.age0, 30.0);
  EXPECT_EQ(a.ageMax, 80.0);
  EXPECT_EQ(a.dilMax, 0.3);
  EXPECT_TRUE(a.validate(nullptr));
  // A scene that validates gives options the solver accepts.
  EXPECT_TRUE(springModelOptions(Scene{}.skin).validate(0).ok());
}

TEST(AnimScene, RoundTripIsExactToTheBit) {
  const fs::path dir = scratchDir("roundtrip");
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    Scene s = richScene(seed);
    s.face.mask = (dir / "masks" / "face.json").lexically_normal();
    s.face.mesh = (dir / "scan.obj").lexically_normal();
    ASSERT_TRUE(validateScene(s).ok()) << validateScene(s).error().message;
    const fs::path file = dir / "shot.mimic";
    ASSERT_TRUE(saveScene(file, s).ok());
    Expected<Scene> back = loadScene(file);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_TRUE(*back == s) << "seed " << seed;
    const std::vector<double> a = allDoubles(s), b = allDoubles(*back);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(sameBits(a[i], b[i])) << i;
    // And the text is a fixed point.
    EXPECT_EQ(serializeScene(*back, dir), serializeScene(s, dir));
  }
}

TEST(AnimScene, MinimalFileGetsDefaultsAndTheBuiltInFace) {
  Expected<Scene> s = parseScene(R"({"format": "mimic-scene", "version": 1})", "min.mimic", "");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s->face.isDefault());
  EXPECT_TRUE(*s == Scene{});
}

TEST(AnimScene, CompactKeysGetAutoClampedBezierHandles) {
  Expected<Scene> s = parseScene(R"({"format": "mimic-scene", "version": 1,
    "channels": [{"target": "action:jaw_open", "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 1},
                                                         {"t": 2, "v": 0}]}]})",
                                 "k.mimic", "");
  ASSERT_TRUE(s.ok()) << s.error().message;
  const Curve& c = s->channels[0].curve;
  ASSERT_EQ(c.keys.size(), 3u);
  EXPECT_EQ(c.keys[1].interpolation, Interpolation::Bezier);
  EXPECT_EQ(c.keys[1].leftType, HandleType::AutoClamped);
  // The middle key is a maximum: auto-clamped makes it flat, and it has handles on both sides.
  EXPECT_EQ(c.keys[1].left.y, 1.0);
  EXPECT_EQ(c.keys[1].right.y, 1.0);
  EXPECT_LT(c.keys[1].left.x, 1.0);
  EXPECT_GT(c.keys[1].right.x, 1.0);
  EXPECT_DOUBLE_EQ(evaluateChannels(*s, 1.0).actions.at("jaw_open"), 1.0);
}

TEST(AnimScene, RelativePathsResolveAgainstTheSceneDirectory) {
  const fs::path dir = scratchDir("paths");
  fs::create_directories(dir / "shots");
  const std::string text = R"({"format": "mimic-scene", "version": 1,
    "face": {"mask": "../masks/jane.json", "mesh": "jane.obj", "landmarks": "/abs/lm.json"}})";
  ASSERT_TRUE(writeFileAtomically(dir / "shots" / "a.mimic", text).ok());
  Expected<Scene> s = loadScene(dir / "shots" / "a.mimic");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->face.mask, (dir / "masks" / "jane.json").lexically_normal());
  EXPECT_EQ(s->face.mesh, (dir / "shots" / "jane.obj").lexically_normal());
  EXPECT_EQ(s->face.landmarks, fs::path("/abs/lm.json"));
  // Saved elsewhere, the paths are rewritten relative to the new file and still resolve.
  fs::create_directories(dir / "other" / "deep");
  const fs::path moved = dir / "other" / "deep" / "b.mimic";
  ASSERT_TRUE(saveScene(moved, *s).ok());
  Expected<std::string> written = readFile(moved);
  ASSERT_TRUE(written.ok());
  EXPECT_THAT(*written, HasSubstr("\"mask\":\"../../masks/jane.json\""));
  Expected<Scene> again = loadScene(moved);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->face, s->face);
}

TEST(AnimScene, UnknownFormatOrVersionIsRefusedNamingTheFile) {
  Expected<Scene> v = parseScene(R"({"format": "mimic-scene", "version": 2})", "shot.mimic", "");
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().message,
            "shot.mimic: /version: version 2 is not supported (this Mimic reads version 1)");
  Expected<Scene> f =
      parseScene(R"({"format": "mimic-wrinkle-mask", "version": 1})", "mask.json", "");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().message, "mask.json: /format: \"mimic-wrinkle-mask\" is not a Mimic scene");
  Expected<Scene> none = parseScene(R"({"version": 1})", "x.mimic", "");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().message, "x.mimic: /format: is missing");
  Expected<Scene> syntax = parseScene("{\"format\": \n  nope}", "bad.mimic", "");
  ASSERT_FALSE(syntax.ok());
  EXPECT_THAT(syntax.error().message, HasSubstr("bad.mimic:2:"));
  Expected<Scene> array = parseScene("[]", "arr.mimic", "");
  ASSERT_FALSE(array.ok());
  EXPECT_THAT(array.error().message, HasSubstr("arr.mimic: the top level must be"));
}

// One bad-file class per case: the exact path-qualified message.
struct BadCase {
  const char* body;  // members after format and version
  const char* message;
};

TEST(AnimScene, EachBadFileClassGivesItsPathQualifiedMessage) {
  const BadCase cases[] = {
      {R"("skin": {"edge_stiffness": -1})",
       "/skin/edge_stiffness: must be in [0.0, 1000000000.0], not -1.0"},
      {R"("skin": {"vertex_mass": 0})",
       "/skin/vertex_mass: must be in [1e-06, 1000000.0], not 0.0"},
      {R"("skin": {"damping": "soft"})", "/skin/damping: must be a number"},
      {R"("skin": {"age0": 50, "age_max": 40})",
       "/skin/age_max: must be greater than age0 (50.0), not 40.0"},
      {R"("skin": {"stiffness": 3})", "/skin/stiffness: is not a known member"},
      {R"("fps": 0)", "/fps: must be in (0, 1000.0], not 0.0"},
      {R"("fps": -24)", "/fps: must be in (0, 1000.0], not -24.0"},
      {R"("frames": [10, 5])", "/frames: the first frame (10) must not be after the last (5)"},
      {R"("frames": [1.5, 5])", "/frames: must be [first, last], two integers"},
      {R"("frames": [1, 9223372036854775808])", "/frames: frames must be in [-1e7, 1e7]"},
      {R"("frames": [-10000001, 5])", "/frames: frames must be in [-1e7, 1e7]"},
      {R"("camera": {"fov": 180})", "/camera/fov: must be in (0, 180) degrees, not 180.0"},
      {R"("camera": {"pitch": 91})", "/camera/pitch: must be in [-90.0, 90.0], not 91.0"},
      {R"("camera": {"distance": "near"})", "/camera/distance: must be \"auto\" or a number (mm)"},
      {R"("camera": {"distance": -3})",
       "/camera/distance: must be \"auto\" or a distance in (0, 1e6] mm, not -3.0"},
      {R"("lights": {"key": {"direction": [0, 0, 0]}})",
       "/lights/key/direction: must be a finite, non-zero vector"},
      {R"("lights": {"fill": {"intensity": -1}})",
       "/lights/fill/intensity: must be in [0.0, 1000000.0], not -1.0"},
      {R"("face": {"mask": ""})", "/face/mask: must not be empty"},
      {R"("face": {"mask": 3})", "/face/mask: must be a string"},
      {R"("channels": {})", "/channels: must be an array"},
      {R"("channels": [{"target": "mood", "keys": [{"t": 0, "v": 0}]}])",
       "/channels/0/target: \"mood\" is not a target (\"action:<id>\", \"age\" or "
       "\"emphasis:<wrinkle id>\")"},
      {R"("channels": [{"target": "age", "keys": []}])",
       "/channels/0/keys: must have at least one key"},
      {R"("channels": [{"target": "age", "keys": [{"t": "0", "v": 30}]}])",
       "/channels/0/keys/0/t: must be a number"},
      {R"("channels": [{"target": "age", "keys": [{"t": 0}]}])",
       "/channels/0/keys/0/v: is missing"},
      {R"("channels": [{"target": "age", "keys": [{"t": 0, "v": -1}]}])",
       "/channels/0/keys/0/v: must be >= 0 for age, not -1.0"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1, "v": 30}, {"t": 0.5, "v": 31}]}])",
       "/channels/0/keys/1/t: must be later than key 0 (t = 1.0), not 0.5"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1, "v": 30}, {"t": 1, "v": 31}]}])",
       "/channels/0/keys/1/t: duplicates the time of key 0 (t = 1.0)"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1, "v": 30, "interpolation": "smooth"}]}])",
       "/channels/0/keys/0/interpolation: \"smooth\" is not an interpolation (constant, linear, "
       "bezier)"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1, "v": 30, "handles": ["free", "x"],
          "left": [0, 30], "right": [2, 30]}]}])",
       "/channels/0/keys/0/handles/1: \"x\" is not a handle type (free, aligned, vector, auto, "
       "auto-clamped)"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1, "v": 30, "handles": "free",
          "left": [0, 30]}]}])",
       "/channels/0/keys/0/right: is missing (the right handle is free)"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1, "v": 30, "handles": "aligned",
          "left": [1.5, 30], "right": [2, 30]}]}])",
       "/channels/0/keys/0/left: must not be later than its key (t = 1.0), not at t = 1.5"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1, "v": 30, "handles": "free",
          "left": [0, 30], "right": [2]}]}])",
       "/channels/0/keys/0/right: must be an array of 2 numbers"},
      {R"("channels": [{"target": "age", "extrapolation": "mirror", "keys": [{"t": 1, "v": 3}]}])",
       "/channels/0/extrapolation: \"mirror\" is not an extrapolation (constant, linear, cyclic)"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1, "v": 3}]},
                        {"target": "age", "keys": [{"t": 1, "v": 3}]}])",
       "/channels/1/target: \"age\" is already animated by /channels/0"},
      {R"("channels": [{"target": "action:", "keys": [{"t": 1, "v": 3}]}])",
       "/channels/0/target: \"action:\" is not a target (\"action:<id>\", \"age\" or "
       "\"emphasis:<wrinkle id>\")"},
      {R"("channels": [{"target": "age", "keys": [{"t": 1e400, "v": 3}]}])", "invalid JSON"},
  };
  for (const BadCase& c : cases) {
    const std::string text =
        std::string(R"({"format": "mimic-scene", "version": 1, )") + c.body + "}";
    Expected<Scene> s = parseScene(text, "bad.mimic", "");
    ASSERT_FALSE(s.ok()) << c.body;
    EXPECT_THAT(s.error().message, HasSubstr(c.message)) << c.body;
    EXPECT_EQ(s.error().message.rfind("bad.mimic", 0), 0u) << s.error().message;
    if (std::string(c.message) != "invalid JSON") {  // one problem, one line
      EXPECT_EQ(s.error().message, std::string("bad.mimic: ") + c.message);
    }
  }
}

TEST(AnimScene, SeveralProblemsInOneFileAreAllReported) {
  const std::string text = R"({"format": "mimic-scene", "version": 1,
    "skin": {"bend_stiffness": -4, "age0": "old"},
    "fps": 0,
    "frames": [9, 3],
    "channels": [
      {"target": "age", "keys": [{"t": 0, "v": 30}, {"t": 2, "v": 40}]},
      {"target": "action:jaw_open", "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 1}, {"t": 1, "v": 2},
                                             {"t": 3, "v": 0}, {"t": 2, "v": 1}, {"t": 4, "v": 1},
                                             {"t": 5, "v": 0}, {"t": "late", "v": 0}]},
      {"target": "emphasis:forehead_1", "extrapolation": 3, "keys": [{"t": 0, "v": -2}]}
    ]})";
  Expected<Scene> s = parseScene(text, "many.mimic", "");
  ASSERT_FALSE(s.ok());
  const std::string& m = s.error().message;
  for (const char* expected :
       {"many.mimic: /skin/bend_stiffness: must be in", "many.mimic: /skin/age0: must be a number",
        "many.mimic: /fps: must be in", "many.mimic: /frames: the first frame (9)",
        "many.mimic: /channels/1/keys/7/t: must be a number",
        "many.mimic: /channels/2/extrapolation: must be a string",
        "many.mimic: /channels/2/keys/0/v: must be >= 0 for an emphasis"})
    EXPECT_THAT(m, HasSubstr(expected));
  // Channel 1's order is not checked once one of its times is unreadable (no echo errors);
  // a file with readable times reports each out-of-order key.
  EXPECT_THAT(m, ::testing::Not(HasSubstr("/channels/1/keys/2/t")));
  const std::string ordered = R"({"format": "mimic-scene", "version": 1, "channels": [
      {"target": "action:jaw_open", "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 1}, {"t": 1, "v": 2},
                                             {"t": 3, "v": 0}, {"t": 2, "v": 1}]}]})";
  Expected<Scene> o = parseScene(ordered, "o.mimic", "");
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.error().message, HasSubstr("/channels/0/keys/2/t: duplicates the time of key 1"));
  EXPECT_THAT(o.error().message, HasSubstr("/channels/0/keys/4/t: must be later than key 3"));
  EXPECT_EQ(std::count(m.begin(), m.end(), '\n') + 1, 7) << m;
}

TEST(AnimScene, InMemoryValidationCatchesNaNAndSaveRefusesIt) {
  Scene s = richScene(3);
  s.channels[1].curve.keys[2].value = std::nan("");
  s.skin.damping = -1;
  Status st = validateScene(s);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("/channels/1/keys/2/v: must be finite"));
  EXPECT_THAT(st.error().message, HasSubstr("/skin/damping: must be in"));
  const fs::path dir = scratchDir("nan");
  Status saved = saveScene(dir / "nan.mimic", s);
  ASSERT_FALSE(saved.ok());
  EXPECT_THAT(saved.error().message, HasSubstr("nan.mimic"));
  EXPECT_FALSE(fs::exists(dir / "nan.mimic"));
}

TEST(AnimScene, FailedSaveLeavesTheOldFile) {
  const fs::path dir = scratchDir("atomic");
  const fs::path file = dir / "shot.mimic";
  const Scene good = richScene(7);
  ASSERT_TRUE(saveScene(file, good).ok());
  Expected<std::string> before = readFile(file);
  ASSERT_TRUE(before.ok());
  // An invalid scene is refused before anything is written.
  Scene bad = good;
  bad.fps = -1;
  EXPECT_FALSE(saveScene(file, bad).ok());
  EXPECT_EQ(*readFile(file), *before);
  // A write that fails half-way (the directory turned read-only) leaves the old file too.
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  Scene other = good;
  other.fps = 60;
  const Status st = saveScene(file, other);
  fs::permissions(dir, fs::perms::owner_all);
  if (::geteuid() != 0) {  // root writes anyway
    EXPECT_FALSE(st.ok());
    EXPECT_THAT(st.error().message, HasSubstr("shot.mimic"));
    EXPECT_EQ(*readFile(file), *before);
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "shot.mimic") << "temporary file left: " << e.path();
}

TEST(AnimScene, TargetsAreCheckedAgainstTheMasksIds) {
  Scene s;
  for (const char* t :
       {"action:jaw_open", "action:smile", "emphasis:forehead_1", "age", "emphasis:dimple"}) {
    Channel c;
    c.target = *channelTargetFromString(t);
    c.curve.keys.push_back(Key{});
    s.channels.push_back(c);
  }
  EXPECT_EQ(toString(s.channels[0].target), "action:jaw_open");
  EXPECT_FALSE(channelTargetFromString("emphasis:").has_value());
  EXPECT_FALSE(channelTargetFromString("Age").has_value());
  Status st = validateSceneTargets(s, {"jaw_open", "mentalis"}, {"forehead_1"}, "t.mimic");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message,
            "t.mimic: /channels/1/target: \"smile\" is not a facial action of the face's mask\n"
            "t.mimic: /channels/4/target: \"dimple\" is not a wrinkle of the face's mask");
  EXPECT_TRUE(validateSceneTargets(s, {"jaw_open", "smile"}, {"forehead_1", "dimple"}).ok());
}

TEST(AnimScene, EvaluatesEveryChannelAtATime) {
  Expected<Scene> s = parseScene(R"({"format": "mimic-scene", "version": 1, "skin": {"age": 44},
    "channels": [
      {"target": "action:jaw_open", "keys": [{"t": 0, "v": 0, "interpolation": "linear"},
                                             {"t": 2, "v": 1}]},
      {"target": "emphasis:forehead_1", "keys": [{"t": 0, "v": 2, "interpolation": "constant"},
                                                 {"t": 1, "v": 0}]}]})",
                                 "e.mimic", "");
  ASSERT_TRUE(s.ok()) << s.error().message;
  ChannelValues v = evaluateChannels(*s, 0.5);
  EXPECT_EQ(v.age, 44.0);  // no age channel: the skin's age
  EXPECT_DOUBLE_EQ(v.actions.at("jaw_open"), 0.25);
  EXPECT_EQ(v.emphasis.at("forehead_1"), 2.0);
  EXPECT_EQ(v.actions.size(), 1u);
  EXPECT_EQ(evaluateChannels(*s, 1.5).emphasis.at("forehead_1"), 0.0);
  EXPECT_DOUBLE_EQ(s->frameTime(36), 1.5);
}

TEST(AnimScene, FuzzSeedCorpusHoldsValidScenesThatRoundTrip) {
  const fs::path corpus =
      fs::path(MIMIC_SOURCE_DIR) / "tools" / "fuzz" / "corpus" / "scene_json_fuzz";
  ASSERT_TRUE(fs::is_directory(corpus)) << corpus;
  int seeds = 0;
  for (const auto& entry : fs::directory_iterator(corpus)) {
    Expected<Scene> s = loadScene(entry.path());
    ASSERT_TRUE(s.ok()) << s.error().message;
    const fs::path base = entry.path().parent_path();
    Expected<Scene> back = parseScene(serializeScene(*s, base), "again", base);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_TRUE(*back == *s) << entry.path();
    ++seeds;
  }
  EXPECT_GE(seeds, 3);
}

}  // namespace
}  // namespace mimic
