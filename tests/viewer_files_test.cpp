// The viewer's recent files and autosave (recent_files.h, autosave.h): the list's rules and
// file, the user folders from XDG/HOME, and on the offscreen viewer: recent files persisting
// across viewers and surviving a corrupt file, an autosave written after an edit, recovered
// after the viewer is destroyed without saving (and after a `mimic view` process ends without
// quitting), declined, and removed by a save. Folders point at a temp directory.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "cli_helpers.h"
#include "mimic/mask/mask_io.h"
#include "mimic/util/atomic_file.h"
#include "mimic/viewer/autosave.h"
#include "mimic/viewer/recent_files.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("viewer_files_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path touch(const std::string& name) {
    std::ofstream(dir_ / name) << "x";
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(Files, RecentListKeepsOrderRepeatsOnceAndItsCapacity) {
  RecentFiles r(3);
  r.add(dir_ / "a.mimic");
  r.add(dir_ / "b.mimic");
  r.add(dir_ / "sub" / ".." / "a.mimic");  // the same file: moves to the front
  ASSERT_EQ(r.files().size(), 2u);
  EXPECT_EQ(r.files()[0], dir_ / "a.mimic");
  EXPECT_EQ(r.files()[1], dir_ / "b.mimic");
  r.add(dir_ / "c.mimic");
  r.add(dir_ / "d.mimic");
  ASSERT_EQ(r.files().size(), 3u);  // b, the oldest, fell off
  EXPECT_EQ(r.files()[0], dir_ / "d.mimic");
  EXPECT_EQ(r.files()[2], dir_ / "a.mimic");
  // Round trip through the file (written atomically, folder created).
  const fs::path file = dir_ / "config" / "mimic" / "recent.json";
  ASSERT_TRUE(r.save(file).ok());
  std::string warning;
  const RecentFiles back = RecentFiles::load(file, &warning, 3);
  EXPECT_TRUE(warning.empty()) << warning;
  EXPECT_EQ(back.files(), r.files());
  // Only existing files survive removeMissing.
  touch("c.mimic");
  RecentFiles m = back;
  EXPECT_EQ(m.removeMissing(), 2u);
  ASSERT_EQ(m.files().size(), 1u);
  EXPECT_EQ(m.files()[0], dir_ / "c.mimic");
}

TEST_F(Files, ACorruptRecentFileIsIgnoredWithAWarning) {
  for (const char* text :
       {"{not json", "[]", R"({"format": "mimic-recent-files", "version": 9, "files": []})",
        R"({"format": "mimic-recent-files", "version": 1, "files": [3]})"}) {
    std::ofstream(dir_ / "recent.json") << text;
    std::string warning;
    const RecentFiles r = RecentFiles::load(dir_ / "recent.json", &warning);
    EXPECT_TRUE(r.files().empty()) << text;
    EXPECT_NE(warning.find("recent.json"), std::string::npos) << warning;
  }
  std::string warning;
  EXPECT_TRUE(RecentFiles::load(dir_ / "none.json", &warning).files().empty());
  EXPECT_TRUE(warning.empty());  // no file yet is no problem
}

TEST_F(Files, UserFoldersFollowXdgThenHome) {
  const char* oldConfig = std::getenv("XDG_CONFIG_HOME");
  const char* oldState = std::getenv("XDG_STATE_HOME");
  const std::string savedConfig = oldConfig ? oldConfig : "", savedState = oldState ? oldState : "";
  setenv("XDG_CONFIG_HOME", (dir_ / "cfg").c_str(), 1);
  setenv("XDG_STATE_HOME", (dir_ / "st").c_str(), 1);
  EXPECT_EQ(*userConfigDirectory(), dir_ / "cfg" / "mimic");
  EXPECT_EQ(*userStateDirectory(), dir_ / "st" / "mimic");
  unsetenv("XDG_CONFIG_HOME");
  setenv("XDG_STATE_HOME", "relative/path", 1);  // not absolute: ignored, as the spec says
  const fs::path home = std::getenv("HOME");
  EXPECT_EQ(*userConfigDirectory(), home / ".config" / "mimic");
  EXPECT_EQ(*userStateDirectory(), home / ".local" / "state" / "mimic");
  if (oldConfig) setenv("XDG_CONFIG_HOME", savedConfig.c_str(), 1);
  if (oldState)
    setenv("XDG_STATE_HOME", savedState.c_str(), 1);
  else
    unsetenv("XDG_STATE_HOME");
}

TEST_F(Files, AutosavesAreKeyedToTheScenePath) {
  const fs::path a = autosavePath(dir_, dir_ / "x" / "shot.mimic");
  const fs::path b = autosavePath(dir_, dir_ / "y" / "shot.mimic");
  EXPECT_NE(a, b);
  EXPECT_EQ(a, autosavePath(dir_, dir_ / "x" / "." / "shot.mimic"));
  EXPECT_EQ(a.parent_path(), dir_ / "autosave");
  EXPECT_EQ(a.filename().string().rfind("shot-", 0), 0u);
  EXPECT_EQ(autosavePath(dir_, {}), dir_ / "autosave" / "untitled.mimic");
}

// The offscreen viewer with its folders in the test's directory.
class ViewerFilesTest : public Files {
 protected:
  void SetUp() override {
    Files::SetUp();
    scene_ = dir_ / "shot.mimic";
    ASSERT_TRUE(saveScene(scene_, Scene{}).ok());
  }
  std::unique_ptr<OffscreenViewer> open(const fs::path& scene, double autosave = 0.05) {
    Expected<ViewerDocument> doc = ViewerDocument::open(scene);
    EXPECT_TRUE(doc.ok());
    ViewerOptions o;
    o.samples = 1;
    o.autosaveSeconds = autosave;
    o.configDirectory = dir_ / "config";
    o.stateDirectory = dir_ / "state";
    Expected<std::unique_ptr<OffscreenViewer>> host =
        OffscreenViewer::create(std::move(*doc), 640, 480, o);
    if (!host) return nullptr;
    EXPECT_TRUE((*host)->frame(0.0).ok());
    return std::move(*host);
  }
  ScriptSummary run(OffscreenViewer& host, const std::string& text) {
    Expected<Script> s = parseScript(text, "test.script");
    EXPECT_TRUE(s.ok()) << (s ? "" : s.error().message);
    if (!s) return {false, true, s.error().message};
    ScriptOptions o;
    o.log = [this](const std::string& line) { log_ += line + "\n"; };
    return runScript(*s, host, o);
  }
  double savedAge(const fs::path& scene) {
    Expected<Scene> s = loadScene(scene);
    EXPECT_TRUE(s.ok());
    return s ? s->skin.age : -1.0;
  }
  fs::path scene_;
  std::string log_;
};

TEST_F(ViewerFilesTest, RecentFilesPersistAndSurviveACorruptFile) {
  const fs::path other = dir_ / "other.mimic";
  ASSERT_TRUE(saveScene(other, Scene{}).ok());
  {
    std::unique_ptr<OffscreenViewer> host = open(scene_);
    if (!host) GTEST_SKIP() << "no EGL";
    ASSERT_TRUE(
        run(*host, "open " + other.string() + "\nsave " + (dir_ / "third.mimic").string()).ok);
    ASSERT_EQ(host->viewer().recentFiles().files().size(), 3u);
    EXPECT_EQ(host->viewer().recentFiles().files()[0], dir_ / "third.mimic");
  }
  // A new viewer remembers them, most recent first; a deleted one is marked and refused.
  fs::remove(other);
  {
    std::unique_ptr<OffscreenViewer> host = open(scene_);
    const std::vector<fs::path>& files = host->viewer().recentFiles().files();
    ASSERT_EQ(files.size(), 3u);
    EXPECT_EQ(files[0], scene_);  // opened last
    EXPECT_EQ(files[1], dir_ / "third.mimic");
    EXPECT_EQ(files[2], other);
    ASSERT_TRUE(run(*host, "recent\nopen-recent 3").ok);
    EXPECT_NE(log_.find("other.mimic (missing)"), std::string::npos) << log_;
    EXPECT_NE(host->viewer().status().find("no longer exists"), std::string::npos);
    EXPECT_EQ(host->viewer().recentFiles().files().size(), 2u);
    ASSERT_TRUE(run(*host, "open-recent 2").ok);
    EXPECT_EQ(host->viewer().document().path(), dir_ / "third.mimic");
  }
  // Corrupt: ignored with a status message, the viewer runs, and the next open rewrites it.
  std::ofstream(dir_ / "config" / "recent.json") << "{\"format\": \"mimic-recent-files\", \"vers";
  std::unique_ptr<OffscreenViewer> host = open(scene_);
  ASSERT_TRUE(host);
  EXPECT_TRUE(host->viewer().statusIsError());
  EXPECT_NE(host->viewer().status().find("recent.json"), std::string::npos)
      << host->viewer().status();
  ASSERT_EQ(host->viewer().recentFiles().files().size(), 1u);  // this scene, opened
  std::string warning;
  EXPECT_EQ(RecentFiles::load(dir_ / "config" / "recent.json", &warning).files().size(), 1u);
  EXPECT_TRUE(warning.empty()) << warning;
}

TEST_F(ViewerFilesTest, AnAutosaveIsRecoveredAfterACrashAndRemovedBySaving) {
  fs::path autosave;
  {
    std::unique_ptr<OffscreenViewer> host = open(scene_);
    if (!host) GTEST_SKIP() << "no EGL";
    autosave = host->viewer().autosaveFile();
    ASSERT_TRUE(run(*host, "frames 6").ok);
    EXPECT_FALSE(fs::exists(autosave));              // nothing unsaved, nothing written
    ASSERT_TRUE(run(*host, "age 55\nframes 6").ok);  // 0.1 s > 0.05 s
    ASSERT_TRUE(fs::exists(autosave));
    EXPECT_EQ(savedAge(autosave), 55.0);
    EXPECT_EQ(savedAge(scene_), 30.0);  // the user's file is untouched
    // The viewer is destroyed without saving: a crash, as far as the files know.
  }
  {
    std::unique_ptr<OffscreenViewer> host = open(scene_);
    ASSERT_TRUE(host->viewer().recoveryOffered());
    ASSERT_TRUE(run(*host, "recover yes").ok);
    const ViewerDocument& doc = host->viewer().document();
    EXPECT_EQ(doc.scene().skin.age, 55.0);
    EXPECT_EQ(doc.path(), scene_);
    EXPECT_TRUE(doc.isDirty());
    EXPECT_EQ(savedAge(scene_), 30.0);
    ASSERT_TRUE(run(*host, "save").ok);
    EXPECT_EQ(savedAge(scene_), 55.0);
    EXPECT_FALSE(fs::exists(autosave));
  }
  // Declined: the autosave goes and the scene opens as it is on disk.
  {
    std::unique_ptr<OffscreenViewer> host = open(scene_);
    EXPECT_FALSE(host->viewer().recoveryOffered());
    ASSERT_TRUE(run(*host, "age 70\nautosave").ok);
    EXPECT_TRUE(fs::exists(autosave));
  }
  std::unique_ptr<OffscreenViewer> host = open(scene_);
  ASSERT_TRUE(host->viewer().recoveryOffered());
  ASSERT_TRUE(run(*host, "recover no").ok);
  EXPECT_FALSE(fs::exists(autosave));
  EXPECT_EQ(host->viewer().document().scene().skin.age, 55.0);
  EXPECT_FALSE(run(*host, "recover yes").ok);  // nothing waits any more
}

TEST_F(ViewerFilesTest, AViewerProcessThatEndsWithoutQuittingLeavesARecoverableAutosave) {
  const std::string env = "XDG_STATE_HOME=" + (dir_ / "xdg-state").string() +
                          " XDG_CONFIG_HOME=" + (dir_ / "xdg-config").string() + " ";
  std::ofstream(dir_ / "edit.script") << "slider zygomatic_major_l 1\nkey\nframes 5\n";
  const testing_cli::CliRun first =
      testing_cli::runShell(env + MIMIC_BINARY + " view " + scene_.string() + " --script " +
                            (dir_ / "edit.script").string() + " --autosave 0.05 2>&1");
  ASSERT_EQ(first.code, 0) << first.out;
  const fs::path autosave = autosavePath(dir_ / "xdg-state" / "mimic", scene_);
  ASSERT_TRUE(fs::exists(autosave)) << autosave;
  Expected<Scene> onDisk = loadScene(scene_);
  ASSERT_TRUE(onDisk.ok());
  EXPECT_TRUE(onDisk->channels.empty());  // never the user's file
  std::ofstream(dir_ / "recover.script") << "recover yes\nsave\nrecent\n";
  const testing_cli::CliRun second =
      testing_cli::runShell(env + MIMIC_BINARY + " view " + scene_.string() + " --script " +
                            (dir_ / "recover.script").string() + " 2>&1");
  ASSERT_EQ(second.code, 0) << second.out;
  Expected<Scene> saved = loadScene(scene_);
  ASSERT_TRUE(saved.ok());
  ASSERT_EQ(saved->channels.size(), 1u);
  EXPECT_EQ(toString(saved->channels[0].target), "action:zygomatic_major_l");
  EXPECT_FALSE(fs::exists(autosave));
  EXPECT_NE(second.out.find("recent 1: " + scene_.string()), std::string::npos) << second.out;
  EXPECT_TRUE(fs::exists(dir_ / "xdg-config" / "mimic" / "recent.json"));
}

}  // namespace
}  // namespace mimic
