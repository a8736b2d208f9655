// `mimic scene check`: summary of a good scene, exit 2 with every path-qualified problem for a
// bad one, targets checked against the face's mask, exit 1 for unreadable files.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/util/atomic_file.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct MimicRun {
  int code = -1;
  std::string out, err;
};

MimicRun runMimic(const std::string& args) {
  static int n = 0;
  const fs::path errFile =
      fs::temp_directory_path() /
      ("mimic_scene_cli_err_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
  const std::string cmd = std::string(MIMIC_BINARY) + " " + args + " 2>" + errFile.string();
  MimicRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t got;
  while ((got = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), got);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  Expected<std::string> err = readFile(errFile);
  if (err) r.err = *err;
  fs::remove(errFile);
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("mimic_scene_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  EXPECT_TRUE(writeFileAtomically(dir / name, text).ok());
  return dir / name;
}

std::string wrinkleId() {
  return referenceMask().wrinkles.at(0).id;
}

TEST(AnimSceneCli, GoodSceneSummary) {
  const fs::path dir = scratch("good");
  std::string channels = R"({"target": "emphasis:)" + wrinkleId() +
                         R"(", "keys": [{"t": 0, "v": 1, "interpolation": "linear"},
                                        {"t": 1, "v": 2}]},
      {"target": "age", "keys": [{"t": 0, "v": 30, "interpolation": "linear"}, {"t": 2, "v": 70}]})";
  channels += R"(, {"target": "action:)" + referenceMask().actionIds().at(0) +
              R"(", "keys": [{"t": 0, "v": 0}]})";
  const fs::path file = write(dir, "good.mimic",
                              R"({"format": "mimic-scene", "version": 1,
    "fps": 10, "frames": [0, 20], "channels": [)" +
                                  channels + "]}");
  MimicRun r = runMimic("scene check " + file.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("scene, 10 fps, frames 0..20 (2.1 s)"));
  EXPECT_THAT(r.out, HasSubstr("face: mask built-in"));
  EXPECT_THAT(r.out, HasSubstr("age  2 keys, 0..2 s, constant; over the frames 30..70"));
  MimicRun j = runMimic("scene check --json " + file.string());
  ASSERT_EQ(j.code, 0) << j.err;
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_TRUE(doc["valid"].get<bool>());
  EXPECT_EQ(doc["frames"], nlohmann::json({0, 20}));
  const nlohmann::json& e = doc["channels"][0];
  EXPECT_EQ(e["target"], "emphasis:" + wrinkleId());
  EXPECT_EQ(e["min"].get<double>(), 1.0);
  EXPECT_EQ(e["max"].get<double>(), 2.0);  // held after the last key (constant extrapolation)
  EXPECT_EQ(doc["camera"]["distance"], "auto");
}

TEST(AnimSceneCli, BadSceneExitsTwoWithEveryProblem) {
  const fs::path dir = scratch("bad");
  const fs::path file = write(dir, "bad.mimic", R"({"format": "mimic-scene", "version": 1,
    "fps": -1, "frames": [5, 1],
    "channels": [{"target": "age", "keys": [{"t": 0, "v": 30}, {"t": 0, "v": 40}]}]})");
  MimicRun r = runMimic("scene check " + file.string());
  EXPECT_EQ(r.code, 2);
  const std::string prefix = "mimic scene check: " + file.string() + ": ";
  EXPECT_THAT(r.err, HasSubstr(prefix + "/fps: must be in (0, 1000.0], not -1.0\n"));
  EXPECT_THAT(r.err, HasSubstr(prefix + "/frames: the first frame (5) must not be after"));
  EXPECT_THAT(r.err, HasSubstr(prefix + "/channels/0/keys/1/t: duplicates the time of key 0"));
  EXPECT_TRUE(r.out.empty());
  MimicRun j = runMimic("scene check --json " + file.string());
  EXPECT_EQ(j.code, 2);
  const nlohmann::json doc = nlohmann::json::parse(j.out);
  EXPECT_FALSE(doc["valid"].get<bool>());
  EXPECT_EQ(doc["errors"].size(), 3u);
}

TEST(AnimSceneCli, TargetsAreCheckedAgainstTheMask) {
  const fs::path dir = scratch("targets");
  const fs::path file = write(dir, "t.mimic", R"({"format": "mimic-scene", "version": 1,
    "channels": [{"target": "emphasis:no_such_wrinkle", "keys": [{"t": 0, "v": 1}]},
                 {"target": "action:no_such_action", "keys": [{"t": 0, "v": 1}]}]})");
  MimicRun r = runMimic("scene check " + file.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr(file.string() +
                               ": /channels/0/target: \"no_such_wrinkle\" is not a wrinkle"));
  EXPECT_THAT(r.err, HasSubstr(file.string() +
                               ": /channels/1/target: \"no_such_action\" is not a facial action"));
  // The mask named by the scene supplies the ids: a renamed wrinkle is found there.
  WrinkleMask mask = referenceMask();
  mask.wrinkles[0].id = "no_such_wrinkle";
  fs::create_directories(dir / "masks");
  ASSERT_TRUE(saveMask(dir / "masks" / "m.json", mask).ok());
  const fs::path withMask = write(dir, "m.mimic", R"({"format": "mimic-scene", "version": 1,
    "face": {"mask": "masks/m.json"},
    "channels": [{"target": "emphasis:no_such_wrinkle", "keys": [{"t": 0, "v": 1}]}]})");
  MimicRun m = runMimic("scene check " + withMask.string());
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_THAT(m.out, HasSubstr("face: mask " + (dir / "masks" / "m.json").string()));
}

TEST(AnimSceneCli, UnreadableFilesExitOne) {
  const fs::path dir = scratch("io");
  MimicRun r = runMimic("scene check " + (dir / "absent.mimic").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("absent.mimic"));
  const fs::path file = write(dir, "m.mimic", R"({"format": "mimic-scene", "version": 1,
    "face": {"mask": "nowhere.json"}})");
  MimicRun m = runMimic("scene check " + file.string());
  EXPECT_EQ(m.code, 1);
  EXPECT_THAT(m.err, HasSubstr("/face/mask: "));
  EXPECT_THAT(m.err, HasSubstr("nowhere.json"));
  const fs::path mesh = write(dir, "s.mimic", R"({"format": "mimic-scene", "version": 1,
    "face": {"mesh": "scan.obj"}})");
  MimicRun s = runMimic("scene check " + mesh.string());
  EXPECT_EQ(s.code, 1);
  EXPECT_THAT(s.err, HasSubstr("/face/mesh: " + (dir / "scan.obj").string() + " does not exist"));
  EXPECT_EQ(runMimic("scene check").code, 2);  // usage
}

}  // namespace
}  // namespace mimic
