#include "mimic/viewer/viewer_document.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <map>

#include "mimic/mask/mask_io.h"

namespace mimic {

// One undoable entry of the viewer's history. apply() changes the document completely or not at
// all; revert() restores it exactly.
class ViewerEdit {
 public:
  virtual ~ViewerEdit() = default;
  virtual Status apply(ViewerDocument& doc) = 0;
  virtual void revert(ViewerDocument& doc) = 0;
  virtual std::string label() const = 0;
};

// Slider values. The skin age lives in the scene when no age channel is keyed, so the age
// slider edits the scene too (it is saved).
class PoseEdit : public ViewerEdit {
 public:
  PoseEdit(Pose before, Pose after, double ageBefore, double ageAfter, std::string label,
           std::string mergeKey)
      : before_(std::move(before)),
        after_(std::move(after)),
        sceneAgeBefore_(ageBefore),
        sceneAgeAfter_(ageAfter),
        label_(std::move(label)),
        mergeKey_(std::move(mergeKey)) {}
  Status apply(ViewerDocument& doc) override {
    set(doc, after_, sceneAgeAfter_);
    return {};
  }
  void revert(ViewerDocument& doc) override { set(doc, before_, sceneAgeBefore_); }
  std::string label() const override { return label_; }
  const std::string& mergeKey() const { return mergeKey_; }
  // A continuing drag: the entry keeps its `before` and takes the new end point.
  void extend(Pose after, double sceneAge) {
    after_ = std::move(after);
    sceneAgeAfter_ = sceneAge;
  }

 private:
  static void set(ViewerDocument& doc, const Pose& pose, double sceneAge) {
    doc.pose_ = pose;
    doc.poseChanged();
    ++doc.sliderRevision_;
    if (doc.scene_.skin.age != sceneAge) {
      doc.scene_.skin.age = sceneAge;
      doc.sceneChanged();
    }
  }
  Pose before_, after_;
  double sceneAgeBefore_, sceneAgeAfter_;
  std::string label_, mergeKey_;
};

// A core CurveCommand on the channel of one target. The channel is created (at the end of the
// list) when the target has none and removed when the command leaves its curve without keys;
// revert puts it back where it was.
class CurveEdit : public ViewerEdit {
 public:
  CurveEdit(ChannelTarget target, std::unique_ptr<CurveCommand> command)
      : target_(std::move(target)), command_(std::move(command)) {}
  Status apply(ViewerDocument& doc) override {
    std::vector<Channel>& channels = doc.scene_.channels;
    auto it = std::find_if(channels.begin(), channels.end(),
                           [&](const Channel& c) { return c.target == target_; });
    created_ = it == channels.end();
    if (created_) {
      channels.push_back({target_, Curve{}});
      it = channels.end() - 1;
    }
    index_ = size_t(it - channels.begin());
    if (Status st = command_->apply(it->curve); !st) {
      if (created_) channels.erase(it);
      return st;
    }
    removed_ = it->curve.keys.empty();
    if (removed_) {
      removedExtrapolation_ = it->curve.extrapolation;
      channels.erase(it);
    }
    doc.sceneChanged();
    doc.syncPoseToChannels();
    return {};
  }
  void revert(ViewerDocument& doc) override {
    std::vector<Channel>& channels = doc.scene_.channels;
    if (removed_) {
      Curve empty;
      empty.extrapolation = removedExtrapolation_;
      channels.insert(channels.begin() + ptrdiff_t(index_), {target_, std::move(empty)});
    }
    command_->revert(channels[index_].curve);
    if (created_) channels.erase(channels.begin() + ptrdiff_t(index_));
    doc.sceneChanged();
    doc.syncPoseToChannels();
  }
  std::string label() const override { return command_->label() + " (" + toString(target_) + ")"; }

 private:
  ChannelTarget target_;
  std::unique_ptr<CurveCommand> command_;
  bool created_ = false, removed_ = false;
  Extrapolation removedExtrapolation_ = Extrapolation::Constant;
  size_t index_ = 0;
};

// A change of scene fields that are not channels (the frame range).
class SceneEdit : public ViewerEdit {
 public:
  SceneEdit(std::string label, int start, int end)
      : label_(std::move(label)), start_(start), end_(end) {}
  Status apply(ViewerDocument& doc) override {
    oldStart_ = doc.scene_.frameStart;
    oldEnd_ = doc.scene_.frameEnd;
    doc.scene_.frameStart = start_;
    doc.scene_.frameEnd = end_;
    doc.sceneChanged();
    return {};
  }
  void revert(ViewerDocument& doc) override {
    doc.scene_.frameStart = oldStart_;
    doc.scene_.frameEnd = oldEnd_;
    doc.sceneChanged();
  }
  std::string label() const override { return label_; }

 private:
  std::string label_;
  int start_, end_, oldStart_ = 0, oldEnd_ = 0;
};

// Several edits as one entry (keying the whole pose).
class CompoundEdit : public ViewerEdit {
 public:
  CompoundEdit(std::string label, std::vector<std::unique_ptr<ViewerEdit>> edits)
      : label_(std::move(label)), edits_(std::move(edits)) {}
  Status apply(ViewerDocument& doc) override {
    for (size_t i = 0; i < edits_.size(); ++i)
      if (Status st = edits_[i]->apply(doc); !st) {
        while (i-- > 0) edits_[i]->revert(doc);
        return st;
      }
    return {};
  }
  void revert(ViewerDocument& doc) override {
    for (size_t i = edits_.size(); i-- > 0;) edits_[i]->revert(doc);
  }
  std::string label() const override { return label_; }

 private:
  std::string label_;
  std::vector<std::unique_ptr<ViewerEdit>> edits_;
};

// A recorded take: the scene's channels before and after, and the pose the take began with.
class TakeEdit : public ViewerEdit {
 public:
  TakeEdit(std::vector<Channel> after, Pose poseBefore, std::string label)
      : after_(std::move(after)), poseBefore_(std::move(poseBefore)), label_(std::move(label)) {}
  Status apply(ViewerDocument& doc) override {
    before_ = doc.scene_.channels;
    doc.scene_.channels = after_;
    doc.sceneChanged();
    doc.syncPoseToChannels();
    return {};
  }
  void revert(ViewerDocument& doc) override {
    doc.scene_.channels = before_;
    doc.pose_ = poseBefore_;
    doc.sceneChanged();
    doc.syncPoseToChannels();
  }
  std::string label() const override { return label_; }

 private:
  std::vector<Channel> after_, before_;
  Pose poseBefore_;
  std::string label_;
};

// A core MaskCommand on the document's mask. The pose's emphasis follows the wrinkles by id
// (a renamed wrinkle keeps its value, a new one starts at its own emphasis); an emphasis
// channel follows its wrinkle's rename and goes with its deletion. revert() restores the mask
// (the command's exact revert), the pose and the channels as they were.
class MaskEdit : public ViewerEdit {
 public:
  struct Effects {
    std::string renamedFrom, renamedTo;  // a rename
    std::string deleted;                 // a deletion
    std::string emphasisOf;              // the base emphasis of this wrinkle changed
  };
  MaskEdit(std::unique_ptr<MaskCommand> command, Effects effects)
      : command_(std::move(command)), effects_(std::move(effects)) {}
  Status apply(ViewerDocument& doc) override {
    const std::vector<std::string> oldIds = doc.mask_.wrinkleIds();
    if (Status st = command_->apply(doc.mask_); !st) return st;
    poseBefore_ = doc.pose_;
    channelsBefore_ = doc.scene_.channels;
    std::vector<double> emphasis;
    for (const Wrinkle& w : doc.mask_.wrinkles) {
      const std::string old = w.id == effects_.renamedTo ? effects_.renamedFrom : w.id;
      const auto it = std::find(oldIds.begin(), oldIds.end(), old);
      const bool keep = it != oldIds.end() && w.id != effects_.emphasisOf;
      emphasis.push_back(keep ? poseBefore_.emphasis[size_t(it - oldIds.begin())] : w.emphasis);
    }
    doc.pose_.emphasis = std::move(emphasis);
    std::vector<Channel>& channels = doc.scene_.channels;
    for (size_t c = channels.size(); c-- > 0;) {
      ChannelTarget& t = channels[c].target;
      if (t.kind != ChannelKind::Emphasis) continue;
      if (t.id == effects_.deleted)
        channels.erase(channels.begin() + ptrdiff_t(c));
      else if (!effects_.renamedFrom.empty() && t.id == effects_.renamedFrom)
        t.id = effects_.renamedTo;
    }
    changed(doc);
    return {};
  }
  void revert(ViewerDocument& doc) override {
    command_->revert(doc.mask_);
    doc.pose_ = poseBefore_;
    doc.scene_.channels = channelsBefore_;
    changed(doc);
  }
  std::string label() const override { return command_->label(); }

 private:
  static void changed(ViewerDocument& doc) {
    ++doc.maskRevision_;
    doc.sceneChanged();
    doc.syncPoseToChannels();
    ++doc.sliderRevision_;
  }
  std::unique_ptr<MaskCommand> command_;
  Effects effects_;
  Pose poseBefore_;
  std::vector<Channel> channelsBefore_;
};

namespace {

std::string formatValue(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

Status checkRange(const std::string& what, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    return Error{what + ": " + formatValue(v) + " is outside [" + formatValue(lo) + ", " +
                 formatValue(hi) + "]"};
  return {};
}

template <class T>
std::optional<size_t> indexOf(const std::vector<T>& items, const std::string& id) {
  for (size_t i = 0; i < items.size(); ++i)
    if (items[i].id == id) return i;
  return std::nullopt;
}

}  // namespace

ViewerDocument::ViewerDocument(ViewerDocument&&) noexcept = default;
ViewerDocument& ViewerDocument::operator=(ViewerDocument&&) noexcept = default;
ViewerDocument::~ViewerDocument() = default;

Expected<ViewerDocument> ViewerDocument::create(Scene scene, WrinkleMask mask,
                                                std::filesystem::path path) {
  const std::string name = path.empty() ? std::string("scene") : path.string();
  if (Status st = validateScene(scene); !st) return withContext(st.error(), name);
  if (Status st = validateMask(mask); !st) return withContext(st.error(), name + ": mask");
  if (mask.actions.empty()) return Error{name + ": the mask defines no facial actions"};
  if (Status st = validateSceneTargets(scene, mask.actionIds(), mask.wrinkleIds(), name); !st)
    return st.error();
  ViewerDocument doc;
  doc.scene_ = std::move(scene);
  doc.saved_ = doc.scene_;
  doc.mask_ = std::move(mask);
  doc.path_ = std::move(path);
  doc.frame_ = doc.scene_.frameStart;
  doc.pose_ = doc.defaultPose();
  doc.syncPoseToChannels();
  doc.savedMask_ = serializeMask(doc.mask_);
  return doc;
}

Expected<ViewerDocument> ViewerDocument::open(const std::filesystem::path& path) {
  Expected<Scene> scene = loadScene(path);
  if (!scene) return scene.error();
  Expected<WrinkleMask> mask =
      scene->face.mask.empty() ? referenceMask() : loadMask(scene->face.mask);
  if (!mask) return withContext(mask.error(), path.string() + ": /face/mask");
  return create(std::move(*scene), std::move(*mask), path);
}

Pose ViewerDocument::defaultPose() const {
  Pose p;
  p.amplitudes.assign(mask_.actions.size(), 0.0);
  p.age = scene_.skin.age;
  for (const Wrinkle& w : mask_.wrinkles) p.emphasis.push_back(w.emphasis);
  return p;
}

void ViewerDocument::syncPoseToChannels() {
  const ChannelValues v = evaluateChannels(scene_, time());
  for (const auto& [id, amplitude] : v.actions)
    if (std::optional<size_t> i = indexOf(mask_.actions, id))
      pose_.amplitudes[*i] = std::clamp(amplitude, 0.0, kMaxActionAmplitude);
  for (const auto& [id, emphasis] : v.emphasis)
    if (std::optional<size_t> i = indexOf(mask_.wrinkles, id))
      pose_.emphasis[*i] = std::clamp(emphasis, 0.0, kMaxViewerEmphasis);
  if (scene_.findChannel({ChannelKind::Age, ""})) pose_.age = std::clamp(v.age, 0.0, kMaxViewerAge);
  poseChanged();
}

Status ViewerDocument::execute(std::unique_ptr<ViewerEdit> edit) {
  if (Status st = edit->apply(*this); !st) return st;
  undo_.push_back(std::move(edit));
  redo_.clear();
  return {};
}

Status ViewerDocument::setPose(Pose pose, const std::string& label, const std::string& mergeKey,
                               bool continuing) {
  // Without an age channel the age slider sets the scene's skin age.
  const bool ageKeyed = scene_.findChannel({ChannelKind::Age, ""}) != nullptr;
  const double sceneAge = ageKeyed ? scene_.skin.age : pose.age;
  if (continuing && !undo_.empty())
    if (auto* top = dynamic_cast<PoseEdit*>(undo_.back().get());
        top && top->mergeKey() == mergeKey) {
      top->extend(pose, sceneAge);
      redo_.clear();
      return top->apply(*this);
    }
  if (pose == pose_ && sceneAge == scene_.skin.age) return {};
  return execute(std::make_unique<PoseEdit>(pose_, std::move(pose), scene_.skin.age, sceneAge,
                                            label, mergeKey));
}

std::optional<size_t> ViewerDocument::mirrorAction(size_t action) const {
  // Ids end in _l / _r (the subject's sides); a muscle may have several actions a side
  // (frontalis inner and outer), so the partner is the id with the other suffix.
  const std::string& id = mask_.actions[action].id;
  if (id.size() < 2 || id[id.size() - 2] != '_') return std::nullopt;
  const char side = id.back();
  if (side != 'l' && side != 'r') return std::nullopt;
  const std::string other = id.substr(0, id.size() - 1) + (side == 'l' ? 'r' : 'l');
  return indexOf(mask_.actions, other);
}

Status ViewerDocument::setAmplitude(const std::string& action, double value, bool link,
                                    bool continuing) {
  const std::optional<size_t> i = indexOf(mask_.actions, action);
  if (!i) return Error{"unknown facial action '" + action + "'"};
  if (Status st = checkRange(action, value, 0.0, kMaxActionAmplitude); !st) return st;
  Pose p = pose_;
  p.amplitudes[*i] = value;
  std::string label = action + " = " + formatValue(value);
  if (link)
    if (std::optional<size_t> m = mirrorAction(*i)) {
      p.amplitudes[*m] = value;
      label += " (both sides)";
    }
  return setPose(std::move(p), label, "action:" + action, continuing);
}

Status ViewerDocument::applyPreset(const std::string& expression) {
  const Expression* e = mask_.findExpression(expression);
  if (!e) {
    std::string known;
    for (const Expression& x : mask_.expressions) known += (known.empty() ? "" : ", ") + x.id;
    return Error{"unknown expression preset '" + expression + "' (known: " + known + ")"};
  }
  Pose p = pose_;
  std::fill(p.amplitudes.begin(), p.amplitudes.end(), 0.0);
  for (const auto& [id, amplitude] : e->amplitudes)
    if (std::optional<size_t> i = indexOf(mask_.actions, id))
      p.amplitudes[*i] = std::clamp(amplitude, 0.0, kMaxActionAmplitude);
  return setPose(std::move(p), "preset " + expression, "", false);
}

Status ViewerDocument::setAge(double age, bool continuing) {
  if (Status st = checkRange("age", age, 0.0, kMaxViewerAge); !st) return st;
  Pose p = pose_;
  p.age = age;
  return setPose(std::move(p), "age = " + formatValue(age), "age", continuing);
}

Status ViewerDocument::setEmphasis(const std::string& wrinkle, double value, bool continuing) {
  const std::optional<size_t> i = indexOf(mask_.wrinkles, wrinkle);
  if (!i) return Error{"unknown wrinkle '" + wrinkle + "'"};
  if (Status st = checkRange("emphasis of " + wrinkle, value, 0.0, kMaxViewerEmphasis); !st)
    return st;
  Pose p = pose_;
  p.emphasis[*i] = value;
  return setPose(std::move(p), wrinkle + " emphasis = " + formatValue(value), "emphasis:" + wrinkle,
                 continuing);
}

void ViewerDocument::setFrame(int frame) {
  frame_ = frame;
  syncPoseToChannels();
}

Status ViewerDocument::validateTarget(const ChannelTarget& target) const {
  switch (target.kind) {
    case ChannelKind::Age:
      return {};
    case ChannelKind::Action:
      if (!indexOf(mask_.actions, target.id))
        return Error{"unknown facial action '" + target.id + "'"};
      return {};
    case ChannelKind::Emphasis:
      if (!indexOf(mask_.wrinkles, target.id)) return Error{"unknown wrinkle '" + target.id + "'"};
      return {};
  }
  return Error{"unknown channel kind"};
}

double ViewerDocument::poseValue(const ChannelTarget& target) const {
  switch (target.kind) {
    case ChannelKind::Age:
      return pose_.age;
    case ChannelKind::Action:
      return pose_.amplitudes[*indexOf(mask_.actions, target.id)];
    case ChannelKind::Emphasis:
      return pose_.emphasis[*indexOf(mask_.wrinkles, target.id)];
  }
  return 0.0;
}

std::vector<ChannelTarget> ViewerDocument::changedTargets() const {
  const ChannelValues v = evaluateChannels(scene_, time());
  const Pose base = defaultPose();
  std::vector<ChannelTarget> changed;
  // What the scene gives at the playhead: the channel's value (clamped as the pose is), or
  // the default of an unkeyed target.
  auto check = [&](ChannelTarget t, double value, double keyed, double fallback, double hi) {
    const double scene = scene_.findChannel(t) ? std::clamp(keyed, 0.0, hi) : fallback;
    if (value != scene) changed.push_back(std::move(t));
  };
  auto valueIn = [](const std::map<std::string, double>& m, const std::string& id) {
    auto it = m.find(id);
    return it == m.end() ? 0.0 : it->second;
  };
  for (size_t i = 0; i < mask_.actions.size(); ++i) {
    const std::string& id = mask_.actions[i].id;
    check({ChannelKind::Action, id}, pose_.amplitudes[i], valueIn(v.actions, id), 0.0,
          kMaxActionAmplitude);
  }
  check({ChannelKind::Age, ""}, pose_.age, v.age, base.age, kMaxViewerAge);
  for (size_t i = 0; i < mask_.wrinkles.size(); ++i) {
    const std::string& id = mask_.wrinkles[i].id;
    check({ChannelKind::Emphasis, id}, pose_.emphasis[i], valueIn(v.emphasis, id), base.emphasis[i],
          kMaxViewerEmphasis);
  }
  return changed;
}

Channel* ViewerDocument::findChannel(const ChannelTarget& target) {
  for (Channel& c : scene_.channels)
    if (c.target == target) return &c;
  return nullptr;
}

std::unique_ptr<ViewerEdit> ViewerDocument::curveEdit(const ChannelTarget& target,
                                                      std::unique_ptr<CurveCommand> command) {
  return std::make_unique<CurveEdit>(target, std::move(command));
}

Status ViewerDocument::keyChanged() {
  const std::vector<ChannelTarget> changed = changedTargets();
  if (changed.empty())
    return Error{"nothing to key: every slider matches the scene at frame " +
                 std::to_string(frame_)};
  std::vector<std::unique_ptr<ViewerEdit>> edits;
  for (const ChannelTarget& t : changed)
    edits.push_back(curveEdit(t, mimic::insertKey(time(), poseValue(t))));
  const std::string label = "key " + std::to_string(changed.size()) + " channel" +
                            (changed.size() == 1 ? "" : "s") + " at frame " +
                            std::to_string(frame_);
  return execute(std::make_unique<CompoundEdit>(label, std::move(edits)));
}

Status ViewerDocument::insertKey(const ChannelTarget& target, double time, double value) {
  if (Status st = validateTarget(target); !st) return st;
  if (!std::isfinite(time) || !std::isfinite(value))
    return Error{"key of " + toString(target) + ": time and value must be finite"};
  return execute(curveEdit(target, mimic::insertKey(time, value)));
}

Status ViewerDocument::deleteKeys(const ChannelTarget& target, KeySelection keys) {
  if (!findChannel(target)) return Error{toString(target) + " has no keys"};
  return execute(curveEdit(target, mimic::deleteKeys(std::move(keys))));
}

Status ViewerDocument::moveKeys(const ChannelTarget& target, KeySelection keys, double dt,
                                double dv, bool snap) {
  const Channel* c = findChannel(target);
  if (!c) return Error{toString(target) + " has no keys"};
  if (keys.empty()) return Error{"no keys selected"};
  if (snap) {
    const size_t first = *std::min_element(keys.begin(), keys.end());
    if (first >= c->curve.keys.size())
      return Error{"key " + std::to_string(first) + " of " + toString(target) + " does not exist"};
    const double t0 = c->curve.keys[first].time;
    dt = std::round((t0 + dt) * scene_.fps) / scene_.fps - t0;
  }
  return execute(curveEdit(target, mimic::moveKeys(std::move(keys), dt, dv)));
}

Status ViewerDocument::setInterpolation(const ChannelTarget& target, KeySelection keys,
                                        Interpolation mode) {
  if (!findChannel(target)) return Error{toString(target) + " has no keys"};
  return execute(curveEdit(target, mimic::setInterpolation(std::move(keys), mode)));
}

Status ViewerDocument::editCurves(const std::string& label, std::vector<CurveChange> changes) {
  if (changes.empty()) return Error{label + ": nothing to edit"};
  for (const CurveChange& c : changes)
    if (Status st = validateTarget(c.target); !st) return st;
  if (changes.size() == 1)
    return execute(curveEdit(changes[0].target, std::move(changes[0].command)));
  std::vector<std::unique_ptr<ViewerEdit>> edits;
  for (CurveChange& c : changes) edits.push_back(curveEdit(c.target, std::move(c.command)));
  return execute(std::make_unique<CompoundEdit>(label, std::move(edits)));
}

Status ViewerDocument::setFrameRange(int start, int end) {
  if (end < start)
    return Error{"frame range " + std::to_string(start) + "-" + std::to_string(end) +
                 ": the end is before the start"};
  Scene probe = scene_;
  probe.frameStart = start;
  probe.frameEnd = end;
  if (Status st = validateScene(probe); !st) return st;
  return execute(std::make_unique<SceneEdit>(
      "frame range " + std::to_string(start) + "-" + std::to_string(end), start, end));
}

Status ViewerDocument::previewValue(const ChannelTarget& target, double value) {
  if (Status st = validateTarget(target); !st) return st;
  switch (target.kind) {
    case ChannelKind::Age:
      if (Status st = checkRange("age", value, 0.0, kMaxViewerAge); !st) return st;
      pose_.age = value;
      break;
    case ChannelKind::Action:
      if (Status st = checkRange(target.id, value, 0.0, kMaxActionAmplitude); !st) return st;
      pose_.amplitudes[*indexOf(mask_.actions, target.id)] = value;
      break;
    case ChannelKind::Emphasis:
      if (Status st = checkRange("emphasis of " + target.id, value, 0.0, kMaxViewerEmphasis); !st)
        return st;
      pose_.emphasis[*indexOf(mask_.wrinkles, target.id)] = value;
      break;
  }
  poseChanged();
  ++sliderRevision_;
  return {};
}

Status ViewerDocument::applyTake(std::vector<Channel> channels, Pose poseBefore,
                                 const std::string& label) {
  Scene probe = scene_;
  probe.channels = channels;
  if (Status st = validateScene(probe); !st) return withContext(st.error(), "take");
  if (Status st = validateSceneTargets(probe, mask_.actionIds(), mask_.wrinkleIds(), "take"); !st)
    return st;
  if (poseBefore.amplitudes.size() != pose_.amplitudes.size() ||
      poseBefore.emphasis.size() != pose_.emphasis.size())
    return Error{"take: the pose it began with belongs to another mask"};
  return execute(std::make_unique<TakeEdit>(std::move(channels), std::move(poseBefore), label));
}

bool ViewerDocument::canUndo() const {
  return !undo_.empty();
}
bool ViewerDocument::canRedo() const {
  return !redo_.empty();
}
std::string ViewerDocument::undoLabel() const {
  return undo_.empty() ? "" : undo_.back()->label();
}
std::string ViewerDocument::redoLabel() const {
  return redo_.empty() ? "" : redo_.back()->label();
}

bool ViewerDocument::undo() {
  if (undo_.empty()) return false;
  undo_.back()->revert(*this);
  redo_.push_back(std::move(undo_.back()));
  undo_.pop_back();
  return true;
}

bool ViewerDocument::redo() {
  if (redo_.empty()) return false;
  // Redo re-applies an edit to the exact state it was made on, so it cannot fail.
  Status st = redo_.back()->apply(*this);
  assert(st.ok());
  (void)st;
  undo_.push_back(std::move(redo_.back()));
  redo_.pop_back();
  return true;
}

Status ViewerDocument::save() {
  if (path_.empty()) return Error{"the scene has no file yet: use save-as"};
  return saveAs(path_);
}

bool ViewerDocument::maskEdited() const {
  if (maskCheckedRevision_ != maskRevision_) {
    maskEdited_ = serializeMask(mask_) != savedMask_;
    maskCheckedRevision_ = maskRevision_;
  }
  return maskEdited_;
}

std::filesystem::path ViewerDocument::maskPathFor(const std::filesystem::path& scenePath) {
  return scenePath.parent_path() / (scenePath.stem().string() + ".mask.json");
}

Status ViewerDocument::editMask(std::unique_ptr<MaskCommand> command) {
  if (!command) return Error{"no mask edit"};
  // What the command will do to ids, read before it runs (the commands keep them private).
  MaskEdit::Effects effects;
  const std::string label = command->label();
  WrinkleMask after = mask_;
  if (Status st = command->apply(after); !st) return st;
  const std::vector<std::string> before = mask_.wrinkleIds();
  const std::vector<std::string> ids = after.wrinkleIds();
  if (ids.size() + 1 == before.size()) {
    for (const std::string& id : before)
      if (std::find(ids.begin(), ids.end(), id) == ids.end()) effects.deleted = id;
  } else if (ids.size() == before.size()) {
    for (size_t k = 0; k < ids.size(); ++k)
      if (ids[k] != before[k]) {
        effects.renamedFrom = before[k];
        effects.renamedTo = ids[k];
      }
    for (size_t k = 0; k < ids.size(); ++k)
      if (after.wrinkles[k].emphasis != mask_.wrinkles[k].emphasis) effects.emphasisOf = ids[k];
  }
  if (Status st = validateMask(after); !st) return withContext(st.error(), label);
  // The trial ran on a copy; apply() on the document's mask records its own revert data.
  return execute(std::make_unique<MaskEdit>(std::move(command), std::move(effects)));
}

Status ViewerDocument::saveAs(const std::filesystem::path& path) {
  const std::filesystem::path previousMask = scene_.face.mask;
  if (maskEdited()) {
    // The edited mask goes beside the scene; a file there that the scene does not name is
    // someone else's and stays as it is.
    const std::filesystem::path maskPath = std::filesystem::absolute(maskPathFor(path));
    std::error_code ec;
    const bool named =
        !previousMask.empty() && std::filesystem::equivalent(previousMask, maskPath, ec);
    if (!named && std::filesystem::exists(maskPath))
      return Error{maskPath.string() +
                   " exists and is not this scene's mask: save the scene under another name"};
    if (Status st = saveMask(maskPath, mask_); !st) return st;
    scene_.face.mask = maskPath;
  }
  if (Status st = saveScene(path, scene_); !st) {
    scene_.face.mask = previousMask;
    return st;
  }
  path_ = path;
  saved_ = scene_;
  savedMask_ = serializeMask(mask_);
  maskCheckedRevision_ = ~uint64_t(0);
  return {};
}

Status ViewerDocument::replaceFace(SceneFace face, WrinkleMask mask) {
  if (Status st = validateMask(mask); !st) return withContext(st.error(), "mask");
  if (mask.actions.empty()) return Error{"the new face's mask defines no facial actions"};
  if (Status st = validateSceneTargets(scene_, mask.actionIds(), mask.wrinkleIds()); !st) return st;
  const bool sameIds =
      mask.actionIds() == mask_.actionIds() && mask.wrinkleIds() == mask_.wrinkleIds();
  // Mask edits in the history describe the old mask (maskui): a new one drops them, and the
  // rig is rebuilt from it.
  const bool maskChanged = serializeMask(mask) != serializeMask(mask_);
  const bool maskEdits =
      std::any_of(
          undo_.begin(), undo_.end(),
          [](const auto& e) { return dynamic_cast<const MaskEdit*>(e.get()) != nullptr; }) ||
      std::any_of(redo_.begin(), redo_.end(),
                  [](const auto& e) { return dynamic_cast<const MaskEdit*>(e.get()) != nullptr; });
  if (maskChanged) ++maskRevision_;
  scene_.face = std::move(face);
  mask_ = std::move(mask);
  if (!sameIds || (maskChanged && maskEdits)) {
    undo_.clear();
    redo_.clear();
    pose_ = defaultPose();
    syncPoseToChannels();
  }
  poseChanged();
  sceneChanged();
  return {};
}

Status ViewerDocument::saveCopy(const std::filesystem::path& path) const {
  if (!maskEdited()) return saveScene(path, scene_);
  Scene copy = scene_;
  copy.face.mask = std::filesystem::absolute(maskPathFor(path));
  if (Status st = saveMask(copy.face.mask, mask_); !st) return st;
  return saveScene(path, copy);
}

Expected<ViewerDocument> ViewerDocument::recover(const std::filesystem::path& autosave,
                                                 const std::filesystem::path& path) {
  Expected<ViewerDocument> doc = open(autosave);
  if (!doc) return doc.error();
  doc->path_ = path;
  Expected<Scene> onDisk = loadScene(path);
  // Dirty against the user's file; against an empty scene when it is gone or unreadable.
  doc->saved_ = onDisk ? std::move(*onDisk) : Scene{};
  return doc;
}

}  // namespace mimic
