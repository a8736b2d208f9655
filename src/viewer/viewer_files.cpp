// The viewer's recent files (File > Open Recent) and autosave with crash recovery.
#include <cstdio>
#include <ctime>

#include <imgui.h>

#include "mimic/mask/mask_io.h"
#include "mimic/transfer/transfer_files.h"
#include "mimic/util/atomic_file.h"
#include "mimic/viewer/autosave.h"
#include "mimic/viewer/viewer.h"
#include "mimic/viewer/viewer_transfer.h"
#include "viewer_files.h"
#include "viewer_ui.h"

namespace mimic {

namespace fs = std::filesystem;

void Viewer::initFiles() {
  files_ = std::make_unique<ViewerFiles>();
  Expected<fs::path> config = options_.configDirectory.empty()
                                  ? userConfigDirectory()
                                  : Expected<fs::path>(options_.configDirectory);
  Expected<fs::path> state = options_.stateDirectory.empty()
                                 ? userStateDirectory()
                                 : Expected<fs::path>(options_.stateDirectory);
  std::string warning;
  if (config) {
    files_->recentFile = *config / "recent.json";
    files_->recent = RecentFiles::load(files_->recentFile, &warning);
  }
  if (state) files_->stateDir = *state;
  afterOpen();
  if (!warning.empty()) setStatus(warning, true);
}

const RecentFiles& Viewer::recentFiles() const {
  return files_->recent;
}

void Viewer::afterOpen() {
  ViewerFiles& f = *files_;
  f.autosavedRevision = ~uint64_t(0);
  f.clock = 0.0;
  f.recoverable.clear();
  f.quitHandled = false;
  if (!document_.path().empty() && !f.recentFile.empty()) {
    f.recent.add(document_.path());
    if (Status st = f.recent.save(f.recentFile); !st) setStatus(st.error().message, true);
  }
  if (f.stateDir.empty()) return;
  const fs::path autosave = autosavePath(f.stateDir, document_.path());
  if (autosaveIsNewer(autosave, document_.path())) {
    f.recoverable = autosave;
    f.openRecoveryPopup = true;
    setStatus("unsaved changes of " +
                  (document_.path().empty() ? std::string("an untitled scene")
                                            : document_.path().string()) +
                  " were autosaved: recover them?",
              false);
  }
}

void Viewer::afterSave(const fs::path& previousPath) {
  ViewerFiles& f = *files_;
  if (!f.recentFile.empty()) {
    f.recent.add(document_.path());
    if (Status st = f.recent.save(f.recentFile); !st) setStatus(st.error().message, true);
  }
  if (f.stateDir.empty()) return;
  // The saved scene no longer needs its autosave (nor the untitled one it was before).
  removeAutosave(autosavePath(f.stateDir, previousPath));
  removeAutosave(autosavePath(f.stateDir, document_.path()));
  f.recoverable.clear();
  f.autosavedRevision = ~uint64_t(0);
}

Status Viewer::openRecent(size_t index) {
  const std::vector<fs::path>& list = files_->recent.files();
  if (index >= list.size())
    return Error{"no recent file " + std::to_string(index + 1) + " (there are " +
                 std::to_string(list.size()) + ")"};
  const fs::path path = list[index];
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    files_->recent.remove(path);
    if (!files_->recentFile.empty()) (void)files_->recent.save(files_->recentFile);
    Status st = Error{path.string() + ": no longer exists (removed from the recent files)"};
    report(st);
    return st;
  }
  return openScene(path);
}

fs::path Viewer::autosaveFile() const {
  if (files_->stateDir.empty()) return {};
  return autosavePath(files_->stateDir, document_.path());
}

Expected<bool> Viewer::autosaveNow() {
  ViewerFiles& f = *files_;
  if (f.stateDir.empty()) return Error{"no state folder (XDG_STATE_HOME, HOME): no autosave"};
  const bool unsaved = document_.isDirty() || transfer_->pendingSave();
  if (!unsaved || f.autosavedRevision == document_.sceneRevision()) return false;
  const fs::path file = autosaveFile();
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) return Error{file.parent_path().string() + ": cannot create the folder: " + ec.message()};
  // Never the user's file: the autosave folder only, and the document keeps its path.
  if (Status st = transfer_->saveDocument(file, /*asCopy=*/true); !st) return st.error();
  f.autosavedRevision = document_.sceneRevision();
  return true;
}

void Viewer::tickAutosave(double elapsed) {
  ViewerFiles& f = *files_;
  if (quit_ && !f.quitHandled) {
    // An explicit quit (after the unsaved-changes prompt) is the user's decision.
    if (!f.stateDir.empty()) removeAutosave(autosaveFile());
    f.quitHandled = true;
    return;
  }
  if (options_.autosaveSeconds <= 0.0 || f.stateDir.empty() || !f.recoverable.empty()) return;
  f.clock += elapsed;
  if (f.clock < options_.autosaveSeconds) return;
  f.clock = 0.0;
  Expected<bool> wrote = autosaveNow();
  if (!wrote) setStatus("autosave: " + wrote.error().message, true);
}

bool Viewer::recoveryOffered() const {
  return !files_->recoverable.empty();
}

Status Viewer::recover(bool accept) {
  ViewerFiles& f = *files_;
  if (f.recoverable.empty()) return Error{"no autosave waits to be recovered"};
  const fs::path autosave = f.recoverable;
  f.recoverable.clear();
  if (!accept) {
    removeAutosave(autosave);
    setStatus("discarded the autosave", false);
    return {};
  }
  if (Status st =
          adoptDocument(ViewerDocument::recover(autosave, document_.path()), autosave.string());
      !st)
    return st;
  // The autosave stays until the next clean save, in case this session crashes too.
  f.autosavedRevision = document_.sceneRevision();
  setStatus("recovered the unsaved changes from " + autosave.string() + " (not saved yet)", false);
  return {};
}

void Viewer::drawRecentMenu() {
  RecentFiles& recent = files_->recent;
  if (!ImGui::BeginMenu("Open Recent", !recent.files().empty())) return;
  std::optional<size_t> chosen;
  for (size_t i = 0; i < recent.files().size(); ++i) {
    const fs::path& p = recent.files()[i];
    std::error_code ec;
    const bool exists = fs::exists(p, ec);
    const std::string label =
        p.filename().string() + (exists ? "" : " (missing)") + "##" + std::to_string(i);
    if (ImGui::MenuItem(label.c_str(), nullptr, false, exists)) chosen = i;
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", p.string().c_str());
  }
  ImGui::Separator();
  if (ImGui::MenuItem("Remove missing files")) {
    recent.removeMissing();
    if (!files_->recentFile.empty()) report(recent.save(files_->recentFile));
  }
  ImGui::EndMenu();
  if (chosen) (void)openRecent(*chosen);
}

void Viewer::drawRecoveryPopup() {
  ViewerFiles& f = *files_;
  f.openRecoveryPopup = false;
  if (f.recoverable.empty()) return;
  // Not modal: the scene stays usable (and scripts' clicks reach the panels) until answered.
  const ImGuiIO& io = ImGui::GetIO();
  // In the viewport's top right corner, clear of the face and the panels.
  (void)io;
  ImGui::SetNextWindowPos(ImVec2(float(layout_.viewportX + layout_.viewportWidth) - 8.0f,
                                 float(layout_.viewportY) + 8.0f),
                          ImGuiCond_Always, ImVec2(1.0f, 0.0f));
  ImGui::Begin("Recover unsaved changes", nullptr,
               ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoMove);
  ImGui::Text("%s has unsaved changes from a session that did not end cleanly.",
              document_.path().empty() ? "An untitled scene"
                                       : document_.path().filename().string().c_str());
  ImGui::TextDisabled("%s", f.recoverable.string().c_str());
  if (ImGui::Button("Recover")) (void)recover(true);
  ImGui::SameLine();
  if (ImGui::Button("Discard")) (void)recover(false);
  ImGui::End();
}

}  // namespace mimic
