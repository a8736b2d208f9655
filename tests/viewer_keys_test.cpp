// The viewer's keyboard shortcuts through the path a window's keys take: the offscreen host
// feeds ImGui's IO as ImGui 1.86's GLFW backend does (io.KeyMap, io.KeysDown[] by GLFW key
// code, the modifiers derived from the modifier keys), and the script's `keyboard` action
// types a chord for one frame, so Viewer::handleShortcuts, the curve editor's keys and the
// keymap's bindings run as they do in a window. Each documented shortcut does what
// docs/viewer.md says; keys typed into a text field trigger none; the one shortcut table is what
// the keymap refuses.
#include "mimic/viewer/viewer_keys.h"

#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "mimic/anim/scene.h"
#include "mimic/hid/keymap.h"
#include "mimic/mask/mask_io.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"
#include "viewer_test_support.h"

namespace mimic {
namespace {

std::filesystem::path tempDir() {
  const auto dir =
      std::filesystem::temp_directory_path() / ("viewer_keys_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

const ChannelTarget kJaw{ChannelKind::Action, "jaw_open"};

// --- The table and the key codes, without a viewer ---

TEST(ViewerKeyTable, EveryViewerShortcutIsRefusedByTheKeymapAndNothingElse) {
  const std::vector<hid::ViewerShortcut>& table = hid::viewerShortcuts();
  ASSERT_FALSE(table.empty());
  for (const hid::ViewerShortcut& s : table) {
    hid::Keymap k = hid::Keymap::defaults();
    const std::string chord = hid::toString(s.chord);
    const Status st = k.overlay(
        R"({"format": "mimic-keymap", "version": 1, "keys": {")" + chord + R"(": "record"}})",
        "user.json");
    ASSERT_FALSE(st.ok()) << chord;
    EXPECT_NE(st.error().message.find(chord + " is the viewer's own"), std::string::npos)
        << st.error().message;
  }
  // Chords outside the table stay the keymap's.
  for (const char* free : {"Alt+X", "Ctrl+K", "Shift+A", "Alt+Home", "G"}) {
    hid::Keymap k = hid::Keymap::defaults();
    const std::string text = R"({"format": "mimic-keymap", "version": 1, "keys": {")" +
                             std::string(free) + R"(": "record"}})";
    const Status st = k.overlay(text, "user.json");
    EXPECT_TRUE(st.ok()) << free << ": " << (st.ok() ? "" : st.error().message);
    EXPECT_EQ(k.command(*hid::parseKeyChord(free)), "record");
  }
  // The default keymap and the table share no chord.
  const hid::Keymap defaults = hid::Keymap::defaults();
  for (const auto& [chord, command] : defaults.bindings())
    for (const hid::ViewerShortcut& s : table) EXPECT_NE(chord, s.chord) << command;
}

TEST(ViewerKeyTable, KeyNamesMapToTheGlfwBackendsCodes) {
  // GLFW's printable keys are their ASCII codes; named keys are GLFW's (glfw3.h).
  EXPECT_EQ(glfwKeyCode("A"), 'A');
  EXPECT_EQ(glfwKeyCode("7"), '7');
  EXPECT_EQ(glfwKeyCode("Space"), 32);
  EXPECT_EQ(glfwKeyCode("Escape"), 256);
  EXPECT_EQ(glfwKeyCode("Delete"), 261);
  EXPECT_EQ(glfwKeyCode("Home"), 268);
  EXPECT_EQ(glfwKeyCode("Hyper"), -1);
  for (const std::string& name : hid::keyNames()) EXPECT_GE(glfwKeyCode(name), 0) << name;
  // Ctrl+Shift+Z: left control (341), left shift (340), then Z.
  EXPECT_EQ(glfwKeysOf(*hid::parseKeyChord("Ctrl+Shift+Z")), (std::vector<int>{341, 340, 'Z'}));
  EXPECT_EQ(glfwKeysOf(*hid::parseKeyChord("Alt+A")), (std::vector<int>{342, 'A'}));
}

// --- Through the offscreen viewer ---

class ViewerKeys : public SharedViewerSuite<ViewerKeys> {
 protected:
  static void SetUpTestSuite() {
    std::filesystem::remove_all(tempDir());
    std::filesystem::create_directories(tempDir());
    Scene scene;
    scene.frameEnd = 48;
    Expected<ViewerDocument> doc =
        ViewerDocument::create(scene, referenceMask(), tempDir() / "keys.mimic");
    ASSERT_TRUE(doc.ok());
    ViewerOptions options;
    options.devices.keymapFile = tempDir() / "no-keymap.json";  // the built-in keymap
    open(std::move(doc), 1000, 700, options, tempDir());
  }
  void SetUp() override {
    SharedViewerSuite::SetUp();
    if (IsSkipped()) return;
    while (doc().undo()) {
    }
    viewer().setPlaying(false);
    doc().setFrame(0);
  }
  void run(const std::string& text) {
    const ScriptSummary s = runScriptText(*host_, text);
    ASSERT_TRUE(s.ok) << s.message;
  }
  // The centre of the curve editor's plot, window pixels, as "X Y".
  std::string overCurveEditor() {
    const PixelRect& p = viewer().curveView().plot();
    return std::to_string(p.x + 0.5f * p.width) + " " + std::to_string(p.y + 0.5f * p.height);
  }
};

TEST_F(ViewerKeys, CtrlZUndoesAndCtrlShiftZAndCtrlYRedoBitForBit) {
  const Pose before = doc().pose();
  run("slider zygomatic_major_l 0.8 linked\nslider frontalis_inner_l 0.35");
  const Pose edited = doc().pose();
  ASSERT_NE(edited, before);
  run("keyboard Ctrl+Z");
  EXPECT_NE(doc().pose(), edited);
  run("keyboard Ctrl+Z");
  EXPECT_EQ(doc().pose(), before) << "two undos: the pose bit for bit";
  run("keyboard Ctrl+Shift+Z\nkeyboard Ctrl+Y");
  EXPECT_EQ(doc().pose(), edited) << "redo by either chord";
  // Z without Ctrl, or with Alt, is not undo.
  run("keyboard Z\nkeyboard Ctrl+Alt+Z");
  EXPECT_EQ(doc().pose(), edited);
}

TEST_F(ViewerKeys, CtrlSSavesTheScene) {
  const std::filesystem::path path = tempDir() / "keys.mimic";
  std::filesystem::remove(path);
  run("age 61");
  ASSERT_TRUE(doc().isDirty());
  run("keyboard Ctrl+S");
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(doc().isDirty());
  Expected<Scene> saved = loadScene(path);
  ASSERT_TRUE(saved.ok()) << saved.error().message;
  EXPECT_EQ(*saved, doc().scene());
  EXPECT_DOUBLE_EQ(saved->skin.age, 61.0);
}

TEST_F(ViewerKeys, SpaceTogglesPlayAndTheKeymapsKeysRunTheirCommands) {
  run("keyboard Space");
  EXPECT_TRUE(viewer().playing());
  run("keyboard Space");
  EXPECT_FALSE(viewer().playing());
  run("keyboard Right\nkeyboard Right\nkeyboard Shift+Right");
  EXPECT_EQ(doc().frame(), 12);
  run("keyboard Left\nkeyboard Shift+Left");
  EXPECT_EQ(doc().frame(), 1);
  run("keyboard 3");  // preset:surprise
  const Expression* surprise = doc().mask().findExpression("surprise");
  ASSERT_NE(surprise, nullptr);
  for (const auto& [id, a] : surprise->amplitudes)
    EXPECT_DOUBLE_EQ(doc().poseValue({ChannelKind::Action, id}), a) << id;
  run("keyboard K");  // key_pose: every changed slider keyed at the playhead
  for (const auto& [id, a] : surprise->amplitudes) {
    if (a == 0.0) continue;
    const Channel* c = doc().scene().findChannel({ChannelKind::Action, id});
    ASSERT_NE(c, nullptr) << id;
    ASSERT_EQ(c->curve.keys.size(), 1u);
    EXPECT_DOUBLE_EQ(c->curve.keys[0].value, a);
  }
}

TEST_F(ViewerKeys, FFramesTheFaceOverTheViewportOnly) {
  run("frame-all");
  const Camera framed = viewer().viewportCamera();
  run("zoom 6");
  ASSERT_NE(viewer().viewportCamera().eye, framed.eye);
  run("keyboard F");
  EXPECT_EQ(viewer().viewportCamera().eye, framed.eye);
  EXPECT_EQ(viewer().viewportCamera().target, framed.target);
  // Over the curve editor F is the editor's (frame selected): the face's camera stays.
  run("zoom 6");
  const Camera zoomed = viewer().viewportCamera();
  run("keyboard F " + overCurveEditor());
  EXPECT_EQ(viewer().viewportCamera().eye, zoomed.eye);
}

TEST_F(ViewerKeys, TheCurveEditorsKeysWorkWithTheMouseOverIt) {
  run("key action:jaw_open 0.2\nframe 10\nkey action:jaw_open 0.6\nframe 20\n"
      "key action:jaw_open 0.3\nchannel action:jaw_open\nframes 1");
  CurveEditor& editor = viewer().curveEditor();
  const std::string over = overCurveEditor();
  // Outside the editor, A is nobody's: nothing selected.
  run("keyboard A");
  EXPECT_TRUE(editor.selection().empty());
  run("keyboard A " + over);
  EXPECT_EQ(editor.selection().size(), 3u);
  run("keyboard Alt+A " + over);
  EXPECT_TRUE(editor.selection().empty());
  // Copy all three, paste at frame 25: the earliest lands there.
  run("keyboard A " + over + "\nkeyboard Ctrl+C " + over + "\nframe 25\nkeyboard Ctrl+V " + over);
  const Curve* jaw = &doc().scene().findChannel(kJaw)->curve;
  ASSERT_EQ(jaw->keys.size(), 6u);
  const double fps = doc().scene().fps;
  EXPECT_DOUBLE_EQ(jaw->keys[3].time * fps, 25.0);
  EXPECT_DOUBLE_EQ(jaw->keys[4].value, 0.6);
  EXPECT_EQ(editor.selection().size(), 3u) << "paste selects what it pasted";
  // Home frames all keys, F the selected ones (the pasted three).
  run("keyboard Home " + over);
  EXPECT_EQ(viewer().curveView().range(), editor.framingAll(doc()));
  run("keyboard F " + over);
  EXPECT_EQ(viewer().curveView().range(), editor.framingSelected(doc()));
  EXPECT_NE(editor.framingSelected(doc()), editor.framingAll(doc()));
  // Delete removes the selection, X too; one undo each.
  run("keyboard Delete " + over);
  jaw = &doc().scene().findChannel(kJaw)->curve;
  ASSERT_EQ(jaw->keys.size(), 3u);
  run("select-keys 1\nkeyboard X " + over);
  jaw = &doc().scene().findChannel(kJaw)->curve;
  ASSERT_EQ(jaw->keys.size(), 2u);
  EXPECT_DOUBLE_EQ(jaw->keys[1].value, 0.3);
  run("keyboard Ctrl+Z\nkeyboard Ctrl+Z");
  EXPECT_EQ(doc().scene().findChannel(kJaw)->curve.keys.size(), 6u);
}

TEST_F(ViewerKeys, KeysTypedIntoATextFieldTriggerNoShortcut) {
  // A second scene to open by typing its path into File > Open's field.
  const std::filesystem::path other = tempDir() / "other.mimic";
  Scene otherScene;
  otherScene.frameEnd = 30;
  ASSERT_TRUE(saveScene(other, otherScene).ok());
  // A scene edit (so that the document has something to save: a slider alone is not a scene
  // change), then a slider edit (the one an undo would take back).
  run("range 0 40\nslider zygomatic_major_l 0.5");
  ASSERT_TRUE(doc().isDirty());
  const Pose edited = doc().pose();
  // Ctrl+O opens the dialog, whose path field takes the keyboard.
  run("keyboard Ctrl+O\nframes 1");
  run("keyboard Ctrl+Z\nkeyboard Ctrl+S\nkeyboard Space\nkeyboard K\nkeyboard 3\nkeyboard Right");
  EXPECT_EQ(doc().pose(), edited) << "no undo, no preset";
  EXPECT_TRUE(doc().canUndo());
  EXPECT_FALSE(viewer().playing());
  EXPECT_EQ(doc().frame(), 0);
  EXPECT_TRUE(doc().scene().channels.empty()) << "no key";
  EXPECT_TRUE(doc().isDirty()) << "not saved";
  // The keys went to the field: select all, type the other path, Enter opens it.
  run("keyboard Ctrl+A\ntype " + other.string() + "\nkeyboard Enter\nframes 1");
  EXPECT_EQ(doc().path(), other);
  EXPECT_EQ(doc().scene().frameEnd, 30);
  // The field is gone: keys are shortcuts again.
  run("keyboard Space");
  EXPECT_TRUE(viewer().playing());
  run("keyboard Space");
  // Back to the suite's scene.
  run("open " + (tempDir() / "keys.mimic").string());
}

TEST(ViewerKeysQuit, CtrlQQuitsACleanViewer) {
  const std::filesystem::path dir = tempDir() / "quit";
  std::filesystem::create_directories(dir);
  Expected<ViewerDocument> doc = ViewerDocument::create(Scene{}, referenceMask());
  std::string why;
  std::unique_ptr<OffscreenViewer> host(
      openSharedViewer(std::move(doc), 640, 480, ViewerOptions{}, dir, &why));
  if (!host) GTEST_SKIP() << "no EGL: " << why;
  ASSERT_TRUE(runScriptText(*host, "frames 1\nkeyboard Ctrl+Q").ok);
  EXPECT_TRUE(host->viewer().shouldQuit());
}

TEST(ViewerKeysScript, BadKeyboardLinesNameTheLine) {
  Expected<Script> bad = parseScript("frames 1\nkeyboard Ctrl+Hyper", "k.script");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("k.script:2: keyboard:"), std::string::npos)
      << bad.error().message;
  bad = parseScript("keyboard A 10", "k.script");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("k.script:1: keyboard: give both X and Y"), std::string::npos)
      << bad.error().message;
  EXPECT_TRUE(parseScript("keyboard Ctrl+Shift+Z\nkeyboard A 10 20\ntype abc", "k").ok());
}

}  // namespace
}  // namespace mimic
