#include "mimic/viewer/curve_editor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace mimic {

namespace {

constexpr CurveShortcut kShortcuts[] = {CurveShortcut::SelectAll,      CurveShortcut::SelectNone,
                                        CurveShortcut::FrameAll,       CurveShortcut::FrameSelected,
                                        CurveShortcut::Delete,         CurveShortcut::Copy,
                                        CurveShortcut::PasteAtPlayhead};

void normalise(std::vector<KeyRef>* refs) {
  std::sort(refs->begin(), refs->end());
  refs->erase(std::unique(refs->begin(), refs->end()), refs->end());
}

std::string keyCount(size_t n) {
  return std::to_string(n) + (n == 1 ? " key" : " keys");
}

}  // namespace

const char* toString(CurveShortcut s) {
  switch (s) {
    case CurveShortcut::SelectAll:
      return "select-all";
    case CurveShortcut::SelectNone:
      return "select-none";
    case CurveShortcut::FrameAll:
      return "frame-all";
    case CurveShortcut::FrameSelected:
      return "frame-selected";
    case CurveShortcut::Delete:
      return "delete";
    case CurveShortcut::Copy:
      return "copy";
    case CurveShortcut::PasteAtPlayhead:
      return "paste";
  }
  return "?";
}

std::optional<CurveShortcut> curveShortcutFromString(const std::string& name) {
  for (CurveShortcut s : kShortcuts)
    if (name == toString(s)) return s;
  return std::nullopt;
}

void CurveEditor::show(std::vector<ChannelTarget> targets) {
  shown_.clear();
  for (ChannelTarget& t : targets)
    if (!isShown(t)) shown_.push_back(std::move(t));
  selection_.clear();
  active_.reset();
  forget();
  framingRequested_ = true;
}

void CurveEditor::toggleShown(const ChannelTarget& target) {
  framingRequested_ = true;
  if (std::optional<size_t> i = shownIndex(target)) {
    std::vector<KeyRef> kept;
    for (KeyRef r : selection_) {
      if (r.curve == *i) continue;
      if (r.curve > *i) --r.curve;
      kept.push_back(r);
    }
    selection_ = std::move(kept);
    active_.reset();
    forget();
    shown_.erase(shown_.begin() + ptrdiff_t(*i));
    return;
  }
  shown_.push_back(target);
}

bool CurveEditor::isShown(const ChannelTarget& target) const {
  return shownIndex(target).has_value();
}

std::optional<size_t> CurveEditor::shownIndex(const ChannelTarget& target) const {
  for (size_t i = 0; i < shown_.size(); ++i)
    if (shown_[i] == target) return i;
  return std::nullopt;
}

std::vector<const Curve*> CurveEditor::curves(const ViewerDocument& doc) const {
  std::vector<const Curve*> out;
  for (const ChannelTarget& t : shown_) {
    const Channel* c = doc.scene().findChannel(t);
    out.push_back(c ? &c->curve : nullptr);
  }
  return out;
}

bool CurveEditor::isSelected(KeyRef ref) const {
  return std::binary_search(selection_.begin(), selection_.end(), ref);
}

void CurveEditor::select(const std::vector<KeyRef>& keys, SelectMode mode) {
  switch (mode) {
    case SelectMode::Replace:
      selection_ = keys;
      break;
    case SelectMode::Add:
      selection_.insert(selection_.end(), keys.begin(), keys.end());
      break;
    case SelectMode::Toggle: {
      std::vector<KeyRef> toggled = keys;
      normalise(&toggled);
      std::vector<KeyRef> result;
      std::set_symmetric_difference(selection_.begin(), selection_.end(), toggled.begin(),
                                    toggled.end(), std::back_inserter(result));
      selection_ = std::move(result);
      break;
    }
  }
  normalise(&selection_);
  if (!keys.empty() && isSelected(keys.back())) active_ = keys.back();
  forget();
}

void CurveEditor::selectAll(const ViewerDocument& doc) {
  std::vector<KeyRef> all;
  const std::vector<const Curve*> cs = curves(doc);
  for (size_t c = 0; c < cs.size(); ++c)
    if (cs[c])
      for (size_t k = 0; k < cs[c]->keys.size(); ++k) all.push_back({c, k});
  select(all, SelectMode::Replace);
}

Status CurveEditor::selectIndices(const ViewerDocument& doc, const ChannelTarget& target,
                                  const KeySelection& keys, SelectMode mode) {
  const std::optional<size_t> c = shownIndex(target);
  if (!c) return Error{toString(target) + " is not shown in the curve editor"};
  const Channel* channel = doc.scene().findChannel(target);
  const size_t n = channel ? channel->curve.keys.size() : 0;
  std::vector<KeyRef> refs;
  for (size_t k : keys) {
    if (k >= n)
      return Error{toString(target) + " has no key " + std::to_string(k) + " (it has " +
                   std::to_string(n) + ")"};
    refs.push_back({*c, k});
  }
  select(refs, mode);
  return {};
}

Status CurveEditor::selectFrames(const ViewerDocument& doc, const ChannelTarget& target,
                                 const std::vector<double>& frames, SelectMode mode) {
  const Channel* channel = doc.scene().findChannel(target);
  KeySelection keys;
  const double fps = doc.scene().fps;
  for (double f : frames) {
    std::optional<size_t> found;
    if (channel)
      for (size_t k = 0; k < channel->curve.keys.size(); ++k)
        if (std::abs(channel->curve.keys[k].time * fps - f) <= 1e-6) found = k;
    if (!found) {
      char text[32];
      std::snprintf(text, sizeof text, "%g", f);
      return Error{toString(target) + " has no key at frame " + text};
    }
    keys.push_back(*found);
  }
  return selectIndices(doc, target, keys, mode);
}

void CurveEditor::prune(const ViewerDocument& doc) {
  const std::vector<const Curve*> cs = curves(doc);
  // Where a selected key is now: at its index if it still has the time it had, else the key of
  // its curve with that time (an insert or an undo elsewhere renumbered the keys), else gone.
  const auto find = [&](KeyRef r, std::optional<double> time) -> std::optional<KeyRef> {
    if (r.curve >= cs.size() || !cs[r.curve]) return std::nullopt;
    const std::vector<Key>& keys = cs[r.curve]->keys;
    if (!time) return r.key < keys.size() ? std::optional<KeyRef>(r) : std::nullopt;
    if (r.key < keys.size() && keys[r.key].time == *time) return r;
    for (size_t k = 0; k < keys.size(); ++k)
      if (keys[k].time == *time) return KeyRef{r.curve, k};
    return std::nullopt;
  };
  const bool known = times_.size() == selection_.size();
  std::vector<KeyRef> kept;
  for (size_t i = 0; i < selection_.size(); ++i)
    if (std::optional<KeyRef> r =
            find(selection_[i], known ? std::optional<double>(times_[i]) : std::nullopt))
      kept.push_back(*r);
  selection_ = std::move(kept);
  normalise(&selection_);
  if (active_) active_ = find(*active_, activeTime_);
  remember(doc);
}

void CurveEditor::remember(const ViewerDocument& doc) {
  const std::vector<const Curve*> cs = curves(doc);
  times_.clear();
  for (KeyRef r : selection_) times_.push_back(cs[r.curve]->keys[r.key].time);
  activeTime_.reset();
  if (active_ && active_->curve < cs.size() && cs[active_->curve] &&
      active_->key < cs[active_->curve]->keys.size())
    activeTime_ = cs[active_->curve]->keys[active_->key].time;
}

std::optional<KeyRef> CurveEditor::activeKey() const {
  if (active_ && isSelected(*active_)) return active_;
  if (selection_.empty()) return std::nullopt;
  return selection_.front();
}

KeySelection CurveEditor::selectedKeysOf(size_t curve) const {
  KeySelection keys;
  for (KeyRef r : selection_)
    if (r.curve == curve) keys.push_back(r.key);
  return keys;
}

double CurveEditor::snappedOffset(const ViewerDocument& doc, double dt) const {
  const std::vector<const Curve*> cs = curves(doc);
  double earliest = std::numeric_limits<double>::infinity();
  for (KeyRef r : selection_)
    if (r.curve < cs.size() && cs[r.curve] && r.key < cs[r.curve]->keys.size())
      earliest = std::min(earliest, cs[r.curve]->keys[r.key].time);
  if (!std::isfinite(earliest)) return dt;
  return snapToFrame(earliest + dt, doc.scene().fps) - earliest;
}

void CurveEditor::selectTimes(
    const ViewerDocument& doc,
    const std::vector<std::pair<ChannelTarget, std::vector<double>>>& times) {
  std::vector<KeyRef> refs;
  for (const auto& [target, ts] : times) {
    const std::optional<size_t> c = shownIndex(target);
    const Channel* channel = doc.scene().findChannel(target);
    if (!c || !channel) continue;
    for (size_t k = 0; k < channel->curve.keys.size(); ++k)
      if (std::find(ts.begin(), ts.end(), channel->curve.keys[k].time) != ts.end())
        refs.push_back({*c, k});
  }
  select(refs, SelectMode::Replace);
}

Status CurveEditor::moveSelection(ViewerDocument& doc, double dt, double dv, bool snap) {
  prune(doc);
  if (selection_.empty()) return Error{"move keys: no keys selected"};
  if (!std::isfinite(dt) || !std::isfinite(dv)) return Error{"move keys: the move must be finite"};
  if (snap) dt = snappedOffset(doc, dt);
  const std::vector<const Curve*> cs = curves(doc);
  std::vector<ViewerDocument::CurveChange> changes;
  std::vector<std::pair<ChannelTarget, std::vector<double>>> times;
  for (size_t c = 0; c < shown_.size(); ++c) {
    const KeySelection keys = selectedKeysOf(c);
    if (keys.empty()) continue;
    std::vector<double> moved;
    // The same arithmetic as the command's (time += dt), so the keys are found again exactly.
    for (size_t k : keys) moved.push_back(cs[c]->keys[k].time + dt);
    times.emplace_back(shown_[c], std::move(moved));
    changes.push_back({shown_[c], mimic::moveKeys(keys, dt, dv)});
  }
  const std::optional<KeyRef> active = activeKey();
  const double activeTime = active ? cs[active->curve]->keys[active->key].time + dt : 0.0;
  const ChannelTarget activeTarget = active ? shown_[active->curve] : ChannelTarget{};
  if (Status st = doc.editCurves("Move " + keyCount(selection_.size()), std::move(changes)); !st)
    return st;
  selectTimes(doc, times);
  if (active) {
    const Channel* channel = doc.scene().findChannel(activeTarget);
    if (channel)
      for (size_t k = 0; k < channel->curve.keys.size(); ++k)
        if (channel->curve.keys[k].time == activeTime)
          active_ = KeyRef{*shownIndex(activeTarget), k};
  }
  remember(doc);
  return {};
}

Status CurveEditor::setKeyFrame(ViewerDocument& doc, double frame) {
  prune(doc);
  const std::optional<KeyRef> a = activeKey();
  if (!a) return Error{"key frame: no key selected"};
  if (!std::isfinite(frame)) return Error{"key frame: the frame must be finite"};
  const double t = curves(doc)[a->curve]->keys[a->key].time;
  selection_ = {*a};
  return moveSelection(doc, frame / doc.scene().fps - t, 0.0, false);
}

Status CurveEditor::setKeyValue(ViewerDocument& doc, double value) {
  prune(doc);
  const std::optional<KeyRef> a = activeKey();
  if (!a) return Error{"key value: no key selected"};
  if (!std::isfinite(value)) return Error{"key value: the value must be finite"};
  const Key& key = curves(doc)[a->curve]->keys[a->key];
  // Inserting at a key's own time sets its value exactly and moves its handles with it.
  std::vector<ViewerDocument::CurveChange> changes;
  changes.push_back({shown_[a->curve], mimic::insertKey(key.time, value, key.interpolation)});
  const KeyRef keep = *a;
  if (Status st = doc.editCurves("Set key value", std::move(changes)); !st) return st;
  select({keep}, SelectMode::Replace);
  remember(doc);
  return {};
}

Status CurveEditor::setInterpolation(ViewerDocument& doc, Interpolation mode) {
  prune(doc);
  if (selection_.empty()) return Error{"interpolation: no keys selected"};
  std::vector<ViewerDocument::CurveChange> changes;
  for (size_t c = 0; c < shown_.size(); ++c)
    if (KeySelection keys = selectedKeysOf(c); !keys.empty())
      changes.push_back({shown_[c], mimic::setInterpolation(std::move(keys), mode)});
  return doc.editCurves(std::string("Interpolation ") + toString(mode), std::move(changes));
}

Status CurveEditor::setHandleType(ViewerDocument& doc, HandleSides sides, HandleType type) {
  prune(doc);
  if (selection_.empty()) return Error{"handle type: no keys selected"};
  std::vector<ViewerDocument::CurveChange> changes;
  for (size_t c = 0; c < shown_.size(); ++c)
    if (KeySelection keys = selectedKeysOf(c); !keys.empty())
      changes.push_back({shown_[c], mimic::setHandleType(std::move(keys), sides, type)});
  return doc.editCurves(std::string("Handles ") + toString(type), std::move(changes));
}

Status CurveEditor::setExtrapolation(ViewerDocument& doc, Extrapolation mode) {
  std::vector<ViewerDocument::CurveChange> changes;
  for (const ChannelTarget& t : shown_)
    if (doc.scene().findChannel(t)) changes.push_back({t, mimic::setExtrapolation(mode)});
  if (changes.empty()) return Error{"extrapolation: no shown channel has keys"};
  return doc.editCurves(std::string("Extrapolation ") + toString(mode), std::move(changes));
}

Status CurveEditor::moveHandle(ViewerDocument& doc, KeyRef key, HandleSide side,
                               glm::dvec2 position) {
  prune(doc);
  const std::vector<const Curve*> cs = curves(doc);
  if (key.curve >= cs.size() || !cs[key.curve] || key.key >= cs[key.curve]->keys.size())
    return Error{"move handle: no such key"};
  std::vector<ViewerDocument::CurveChange> changes;
  changes.push_back({shown_[key.curve], mimic::setHandlePosition(key.key, side, position)});
  return doc.editCurves("Move handle", std::move(changes));
}

Status CurveEditor::deleteSelection(ViewerDocument& doc) {
  prune(doc);
  if (selection_.empty()) return Error{"delete keys: no keys selected"};
  std::vector<ViewerDocument::CurveChange> changes;
  for (size_t c = 0; c < shown_.size(); ++c)
    if (KeySelection keys = selectedKeysOf(c); !keys.empty())
      changes.push_back({shown_[c], mimic::deleteKeys(std::move(keys))});
  const std::string label = "Delete " + keyCount(selection_.size());
  if (Status st = doc.editCurves(label, std::move(changes)); !st) return st;
  selection_.clear();
  active_.reset();
  remember(doc);
  return {};
}

Status CurveEditor::copy(const ViewerDocument& doc) {
  prune(doc);
  if (selection_.empty()) return Error{"copy: no keys selected"};
  const std::vector<const Curve*> cs = curves(doc);
  std::vector<std::pair<ChannelTarget, CurveClipboard>> clip;
  for (size_t c = 0; c < shown_.size(); ++c)
    if (KeySelection keys = selectedKeysOf(c); !keys.empty()) {
      Expected<CurveClipboard> copied = copyKeys(*cs[c], keys);
      if (!copied) return copied.error();
      clip.emplace_back(shown_[c], std::move(*copied));
    }
  clipboard_ = std::move(clip);
  return {};
}

Status CurveEditor::paste(ViewerDocument& doc, double time) {
  if (clipboard_.empty()) return Error{"paste: the clipboard is empty (copy keys first)"};
  if (!std::isfinite(time)) return Error{"paste: the time must be finite"};
  double earliest = std::numeric_limits<double>::infinity();
  for (const auto& [target, clip] : clipboard_)
    earliest = std::min(earliest, clip.keys.front().time);
  const double offset = time - earliest;
  std::vector<ViewerDocument::CurveChange> changes;
  std::vector<std::pair<ChannelTarget, std::vector<double>>> times;
  size_t count = 0;
  for (const auto& [target, clip] : clipboard_) {
    std::vector<double> ts;
    for (const Key& k : clip.keys) ts.push_back(k.time + offset);  // as the paste shifts them
    count += ts.size();
    times.emplace_back(target, std::move(ts));
    changes.push_back({target, mimic::pasteKeys(clip, offset)});
  }
  if (Status st = doc.editCurves("Paste " + keyCount(count), std::move(changes)); !st) return st;
  for (const auto& [target, clip] : clipboard_)
    if (!isShown(target)) shown_.push_back(target);
  selectTimes(doc, times);
  remember(doc);
  return {};
}

namespace {

CurveRange fallbackRange(const Scene& s) {
  return {(s.frameStart - 1) / s.fps, (s.frameEnd + 1) / s.fps, 0.0, 1.0};
}

}  // namespace

CurveRange CurveEditor::framingAll(const ViewerDocument& doc, const CurveFramingOptions& o) const {
  std::vector<glm::dvec2> points;
  for (const Curve* c : curves(doc))
    if (c)
      for (const Key& k : c->keys) points.push_back({k.time, k.value});
  return frameRange(points, o.minFrames / doc.scene().fps, o.minValueSpan, o.padding,
                    fallbackRange(doc.scene()));
}

CurveRange CurveEditor::framingSelected(const ViewerDocument& doc,
                                        const CurveFramingOptions& o) const {
  std::vector<glm::dvec2> points;
  const std::vector<const Curve*> cs = curves(doc);
  for (KeyRef r : selection_) {
    if (r.curve >= cs.size() || !cs[r.curve] || r.key >= cs[r.curve]->keys.size()) continue;
    const Key& k = cs[r.curve]->keys[r.key];
    points.push_back({k.time, k.value});
    for (HandleSide side : {HandleSide::Left, HandleSide::Right})
      if (handleShown(*cs[r.curve], r.key, side)) points.push_back(k.handle(side));
  }
  return frameRange(points, o.minFrames / doc.scene().fps, o.minValueSpan, o.padding,
                    fallbackRange(doc.scene()));
}

bool CurveEditor::takeFramingRequest() {
  const bool requested = framingRequested_;
  framingRequested_ = false;
  return requested;
}

Status CurveEditor::run(ViewerDocument& doc, CurveShortcut shortcut) {
  switch (shortcut) {
    case CurveShortcut::SelectAll:
      selectAll(doc);
      return {};
    case CurveShortcut::SelectNone:
      selectNone();
      return {};
    case CurveShortcut::FrameAll:
      frameAll(doc);
      return {};
    case CurveShortcut::FrameSelected:
      frameSelected(doc);
      return {};
    case CurveShortcut::Delete:
      return deleteSelection(doc);
    case CurveShortcut::Copy:
      return copy(doc);
    case CurveShortcut::PasteAtPlayhead:
      return paste(doc, doc.time());
  }
  return {};
}

}  // namespace mimic
