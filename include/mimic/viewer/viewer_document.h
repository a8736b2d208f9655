#pragma once
// ViewerDocument: what the interactive viewer edits, with no window and no GL: the scene (its
// channels are what gets saved), the face's mask, the live pose the sliders show (one amplitude
// per facial action, the age, one emphasis per wrinkle), the playhead, and one undo history for
// every edit the panels make.
//
// Contract. open()/create() validate the scene and its channel targets against the mask; a bad
// file is an Error naming it and leaves the document as it was. The live pose is plain numbers
// the panels set; the viewer turns it into forces on a FaceRig (the document simulates nothing).
// Ranges: amplitudes in [0, kMaxActionAmplitude], age in [0, 150] years, emphasis in [0, 10];
// a value outside, an unknown action, wrinkle or preset is an Error and changes nothing.
//
// Time. The playhead is a frame number (time = frame / fps). setFrame() moves it and sets every
// keyed target of the pose to its channel's value there (clamped like the frame evaluator);
// unkeyed targets keep the values the user set. A target is "changed" when its pose value
// differs from what the scene gives at the playhead (its channel's value, or for an unkeyed
// target the default: amplitude 0, the scene's skin age, the mask's emphasis); keyChanged()
// keys all of them at once.
//
// Undo. Every edit (a slider, a preset, a key insert/move/delete, interpolation) is one entry
// of a single history, so Ctrl+Z undoes the last thing done whatever panel did it. Curve edits
// are the core's CurveCommands (curve_edit.h), applied to the channel of their target; a
// channel is created by its first key and removed with its last. Slider drags merge into one
// entry when `continuing` is set (the same slider, still held). After a curve edit, undo or
// redo the keyed targets follow their channels at the playhead.
//
// Saving goes through saveScene (atomic). isDirty() compares the scene with the one last
// loaded or saved, so undoing back to it clears the flag.
//
// Mask edits (editMask) are the core's MaskCommands (mask_edit.h) in the same history. They
// keep the pose and the channels consistent: a renamed wrinkle takes its emphasis channel
// along, a deleted one takes its channel away (undo puts both back), a new wrinkle starts at
// its own emphasis. An edited mask is saved with the scene: atomically, beside it as
// "<scene>.mask.json" (what `mimic transfer` writes), and the scene then names that file; a
// file of that name the scene does not already name is never overwritten (an Error), and the
// built-in reference mask is never written.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/anim/curve.h"
#include "mimic/anim/curve_edit.h"
#include "mimic/anim/scene.h"
#include "mimic/mask/mask_edit.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/util/expected.h"

namespace mimic {

// The values the sliders show: mask action order, mask wrinkle order.
struct Pose {
  std::vector<double> amplitudes;
  double age = 30.0;
  std::vector<double> emphasis;
  bool operator==(const Pose&) const = default;
};

inline constexpr double kMaxViewerAge = 150.0;
inline constexpr double kMaxViewerEmphasis = 10.0;

class ViewerEdit;

class ViewerDocument {
 public:
  // A document for `scene` on `mask`; `path` is where save() writes (empty: untitled).
  static Expected<ViewerDocument> create(Scene scene, WrinkleMask mask,
                                         std::filesystem::path path = {});
  // Loads a scene file and the mask it names (the built-in reference mask when none).
  static Expected<ViewerDocument> open(const std::filesystem::path& path);

  ViewerDocument(ViewerDocument&&) noexcept;
  ViewerDocument& operator=(ViewerDocument&&) noexcept;
  ~ViewerDocument();

  const Scene& scene() const { return scene_; }
  const WrinkleMask& mask() const { return mask_; }
  const std::filesystem::path& path() const { return path_; }
  const Pose& pose() const { return pose_; }
  bool isDirty() const { return !(scene_ == saved_) || maskEdited(); }
  // True when the mask differs from the one last loaded or saved (undo back clears it).
  bool maskEdited() const;
  // Changes each time the mask changes (so the rig built from it must be rebuilt).
  uint64_t maskRevision() const { return maskRevision_; }
  // Changes each time the pose changes (edits, undo, the playhead), so the viewer knows when
  // to hand new amplitudes to its rig.
  uint64_t poseRevision() const { return poseRevision_; }
  // Changes when a slider edit (or its undo/redo) changes the pose, not when the playhead does:
  // the viewer then leaves the scene's frames for the live pose.
  uint64_t sliderRevision() const { return sliderRevision_; }
  // Changes each time the scene changes (so a frame evaluator of it must be rebuilt).
  uint64_t sceneRevision() const { return sceneRevision_; }

  // Pose edits (undoable). `link`: also set the other side's action of the same muscle.
  Status setAmplitude(const std::string& action, double value, bool link = false,
                      bool continuing = false);
  Status applyPreset(const std::string& expression);
  Status setAge(double age, bool continuing = false);
  Status setEmphasis(const std::string& wrinkle, double value, bool continuing = false);
  // The action on the other side of the same muscle ("zygomatic_major_l" -> "..._r"), if any.
  std::optional<size_t> mirrorAction(size_t action) const;

  // Playhead.
  int frame() const { return frame_; }
  double time() const { return scene_.frameTime(frame_); }
  void setFrame(int frame);

  // Channels and keys (undoable). Targets: "action:<id>", "age", "emphasis:<id>".
  std::vector<ChannelTarget> changedTargets() const;
  double poseValue(const ChannelTarget& target) const;  // precondition: a valid target
  Status validateTarget(const ChannelTarget& target) const;
  // Keys every changed target at the playhead; an Error when nothing changed.
  Status keyChanged();
  Status insertKey(const ChannelTarget& target, double time, double value);
  Status deleteKeys(const ChannelTarget& target, KeySelection keys);
  // Moves keys by (dt, dv); with `snap` the first selected key lands on a whole frame.
  Status moveKeys(const ChannelTarget& target, KeySelection keys, double dt, double dv,
                  bool snap = true);
  Status setInterpolation(const ChannelTarget& target, KeySelection keys, Interpolation mode);
  Status setFrameRange(int start, int end);
  // Core curve commands on several channels as one undo entry (the curve editor's edits of a
  // selection spanning channels): every target is validated, and either every command applies
  // or none does. A single change keeps its command's own label.
  struct CurveChange {
    ChannelTarget target;
    std::unique_ptr<CurveCommand> command;
  };
  Status editCurves(const std::string& label, std::vector<CurveChange> changes);

  // Recording a take from devices (viewer_devices.h). previewValue() shows a value on the
  // sliders without an undo entry (the take is the entry); applyTake() replaces the scene's
  // channels with the take's as one undoable edit whose undo restores the channels exactly and
  // the pose to `poseBefore` (the pose when the take began).
  Status previewValue(const ChannelTarget& target, double value);
  Status applyTake(std::vector<Channel> channels, Pose poseBefore, const std::string& label);
  // Mask edits (undoable; see the contract above). An Error (the command's) changes nothing.
  Status editMask(std::unique_ptr<MaskCommand> command);
  // Where save() writes the edited mask: "<scene stem>.mask.json" beside the scene.
  static std::filesystem::path maskPathFor(const std::filesystem::path& scenePath);

  bool canUndo() const;
  bool canRedo() const;
  bool undo();
  bool redo();
  std::string undoLabel() const;
  std::string redoLabel() const;

  // Atomic; save() to path(); saveAs() also makes `path` the document's path.
  Status save();
  Status saveAs(const std::filesystem::path& path);
  // A copy at `path` (an autosave) that changes nothing in the document: an edited mask is
  // written beside it as "<copy>.mask.json" and the copy names it.
  Status saveCopy(const std::filesystem::path& path) const;

  // Replaces the face (a transfer's result): the scene's face paths and the mask. The scene's
  // channels must name ids of the new mask (else an Error and nothing changes). The pose keeps
  // its values when the new mask has the same actions and wrinkles (a transferred mask does)
  // and the undo history stays; otherwise both are reset. Not an undoable edit: the transfer
  // panel's own history holds the point placements that made the mask.
  Status replaceFace(SceneFace face, WrinkleMask mask);
  // A document recovered from an autosave: the autosave's scene (and the mask it names), with
  // `path` as its file and dirty against what `path` holds now (the user's file is never
  // touched until saved).
  static Expected<ViewerDocument> recover(const std::filesystem::path& autosave,
                                          const std::filesystem::path& path);

 private:
  friend class ViewerEdit;
  friend class PoseEdit;
  friend class CurveEdit;
  friend class SceneEdit;
  friend class CompoundEdit;
  friend class TakeEdit;
  friend class MaskEdit;

  ViewerDocument() = default;
  Status execute(std::unique_ptr<ViewerEdit> edit);
  Status setPose(Pose pose, const std::string& label, const std::string& mergeKey, bool continuing);
  Pose defaultPose() const;
  void syncPoseToChannels();
  void poseChanged() { ++poseRevision_; }
  void sceneChanged() { ++sceneRevision_; }
  Channel* findChannel(const ChannelTarget& target);
  std::unique_ptr<ViewerEdit> curveEdit(const ChannelTarget& target,
                                        std::unique_ptr<CurveCommand> command);

  Scene scene_;
  Scene saved_;
  WrinkleMask mask_;
  std::filesystem::path path_;
  Pose pose_;
  int frame_ = 1;
  uint64_t poseRevision_ = 0;
  uint64_t sceneRevision_ = 0;
  uint64_t sliderRevision_ = 0;
  uint64_t maskRevision_ = 0;
  std::string savedMask_;  // serializeMask of the mask last loaded or saved
  mutable uint64_t maskCheckedRevision_ = ~uint64_t(0);
  mutable bool maskEdited_ = false;
  std::vector<std::unique_ptr<ViewerEdit>> undo_;
  std::vector<std::unique_ptr<ViewerEdit>> redo_;
};

}  // namespace mimic
