#include "mimic/anim/curve_edit.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>

namespace mimic {

namespace {

using glm::dvec2;

// A new key's handles before recalculation: flat, a third of the way to the neighbours.
constexpr double kDefaultHandleReach = 1.0 / 3.0;

Status checkFinite(double x, const char* what) {
  if (!std::isfinite(x)) return Error{std::string(what) + " must be finite"};
  return {};
}

// Sorted, unique, in range.
Expected<KeySelection> normalise(const Curve& c, KeySelection keys) {
  if (keys.empty()) return Error{"no keys selected"};
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  if (keys.back() >= c.keys.size())
    return Error{"key " + std::to_string(keys.back()) + " does not exist (the curve has " +
                 std::to_string(c.keys.size()) + " keys)"};
  return keys;
}

void shiftKey(Key& k, double dt, double dv) {
  k.time += dt;
  k.value += dv;
  k.left += dvec2(dt, dv);
  k.right += dvec2(dt, dv);
}

bool keyFinite(const Key& k) {
  return std::isfinite(k.time) && std::isfinite(k.value) && std::isfinite(k.left.x) &&
         std::isfinite(k.left.y) && std::isfinite(k.right.x) && std::isfinite(k.right.y);
}

// Merges `incoming` keys into `kept` ones: an incoming key replaces a kept key at the same
// time, and of incoming keys that share a time the last one wins. Returns the indices of the
// incoming keys in the result.
KeySelection merge(Curve& c, std::vector<Key> kept, std::vector<Key> incoming) {
  struct Entry {
    Key key;
    bool incoming;
  };
  std::vector<Entry> all;
  for (Key& k : kept) all.push_back({std::move(k), false});
  for (Key& k : incoming) all.push_back({std::move(k), true});
  // Sort by time, incoming after kept at equal times, then keep the last of each time.
  std::stable_sort(all.begin(), all.end(), [](const Entry& a, const Entry& b) {
    if (a.key.time != b.key.time) return a.key.time < b.key.time;
    return !a.incoming && b.incoming;
  });
  c.keys.clear();
  KeySelection where;
  for (size_t i = 0; i < all.size(); ++i) {
    if (i + 1 < all.size() && all[i + 1].key.time == all[i].key.time) continue;
    if (all[i].incoming) where.push_back(c.keys.size());
    c.keys.push_back(std::move(all[i].key));
  }
  return where;
}

// Commands keep the whole curve from before apply(): curves hold tens of keys, and a snapshot
// makes every revert exact by construction.
class SnapshotCommand : public CurveCommand {
 public:
  SnapshotCommand(std::string label, std::function<Status(Curve&)> edit)
      : label_(std::move(label)), edit_(std::move(edit)) {}
  Status apply(Curve& c) override {
    Curve before = c;
    if (Status st = edit_(c); !st) {
      c = std::move(before);
      return st;
    }
    before_ = std::move(before);
    return {};
  }
  void revert(Curve& c) override { c = before_; }
  std::string label() const override { return label_; }

 private:
  std::string label_;
  std::function<Status(Curve&)> edit_;
  Curve before_;
};

std::unique_ptr<CurveCommand> command(std::string label, std::function<Status(Curve&)> edit) {
  return std::make_unique<SnapshotCommand>(std::move(label), std::move(edit));
}

template <class T>
Status statusOf(const Expected<T>& e) {
  if (!e) return e.error();
  return {};
}

}  // namespace

Expected<CurveClipboard> copyKeys(const Curve& c, const KeySelection& keys) {
  Expected<KeySelection> sel = normalise(c, keys);
  if (!sel) return sel.error();
  CurveClipboard clip;
  for (size_t i : *sel) clip.keys.push_back(c.keys[i]);
  return clip;
}

Expected<size_t> insertKeyInPlace(Curve& c, double time, double value, Interpolation ip,
                                  HandleType handles) {
  if (Status st = checkFinite(time, "a key's time"); !st) return st.error();
  if (Status st = checkFinite(value, "a key's value"); !st) return st.error();
  const auto it = std::lower_bound(c.keys.begin(), c.keys.end(), time,
                                   [](const Key& k, double t) { return k.time < t; });
  const size_t i = size_t(it - c.keys.begin());
  if (it != c.keys.end() && it->time == time) {
    // Replacing keeps the key's settings and hand-set handles (Blender's default).
    shiftKey(*it, 0.0, value - it->value);
    it->value = value;  // exact, whatever the rounding of the shift
  } else {
    Key k;
    k.time = time;
    k.value = value;
    k.interpolation = ip;
    k.leftType = k.rightType = handles;
    const double before = i > 0 ? time - c.keys[i - 1].time : 1.0;
    const double after = i < c.keys.size() ? c.keys[i].time - time : 1.0;
    k.left = {time - kDefaultHandleReach * before, value};
    k.right = {time + kDefaultHandleReach * after, value};
    c.keys.insert(it, k);
  }
  recalculateHandles(c);
  return i;
}

Status deleteKeysInPlace(Curve& c, const KeySelection& keys) {
  Expected<KeySelection> sel = normalise(c, keys);
  if (!sel) return sel.error();
  for (auto it = sel->rbegin(); it != sel->rend(); ++it) c.keys.erase(c.keys.begin() + long(*it));
  recalculateHandles(c);
  return {};
}

Expected<KeySelection> moveKeysInPlace(Curve& c, const KeySelection& keys, double dt, double dv) {
  Expected<KeySelection> sel = normalise(c, keys);
  if (!sel) return sel.error();
  if (!std::isfinite(dt) || !std::isfinite(dv)) return Error{"a move must be finite"};
  std::vector<Key> kept, moved;
  size_t s = 0;
  for (size_t i = 0; i < c.keys.size(); ++i) {
    if (s < sel->size() && (*sel)[s] == i) {
      Key k = c.keys[i];
      shiftKey(k, dt, dv);
      if (!keyFinite(k)) return Error{"key " + std::to_string(i) + " would move out of range"};
      moved.push_back(k);
      ++s;
    } else {
      kept.push_back(c.keys[i]);
    }
  }
  KeySelection where = merge(c, std::move(kept), std::move(moved));
  recalculateHandles(c);
  return where;
}

Expected<KeySelection> pasteKeysInPlace(Curve& c, const CurveClipboard& clip, double dt,
                                        double dv) {
  if (clip.keys.empty()) return Error{"the clipboard holds no keys"};
  if (!std::isfinite(dt) || !std::isfinite(dv)) return Error{"a paste offset must be finite"};
  Curve check;
  check.keys = clip.keys;
  if (Status st = validateCurve(check); !st) return Error{"clipboard " + st.error().message};
  std::vector<Key> pasted = clip.keys;
  for (Key& k : pasted) {
    shiftKey(k, dt, dv);
    if (!keyFinite(k)) return Error{"pasted keys would lie out of range"};
  }
  KeySelection where = merge(c, c.keys, std::move(pasted));
  recalculateHandles(c);
  return where;
}

std::unique_ptr<CurveCommand> insertKey(double time, double value, Interpolation ip,
                                        HandleType handles) {
  return command("Insert key",
                 [=](Curve& c) { return statusOf(insertKeyInPlace(c, time, value, ip, handles)); });
}

std::unique_ptr<CurveCommand> deleteKeys(KeySelection keys) {
  const std::string label = keys.size() == 1 ? "Delete key" : "Delete keys";
  return command(label, [keys = std::move(keys)](Curve& c) { return deleteKeysInPlace(c, keys); });
}

std::unique_ptr<CurveCommand> moveKeys(KeySelection keys, double dt, double dv) {
  const std::string label = keys.size() == 1 ? "Move key" : "Move keys";
  return command(label, [keys = std::move(keys), dt, dv](Curve& c) {
    return statusOf(moveKeysInPlace(c, keys, dt, dv));
  });
}

std::unique_ptr<CurveCommand> setHandleType(KeySelection keys, HandleSides sides, HandleType type) {
  return command("Set handle type", [keys = std::move(keys), sides, type](Curve& c) -> Status {
    Expected<KeySelection> sel = normalise(c, keys);
    if (!sel) return sel.error();
    for (size_t i : *sel) {
      if (sides != HandleSides::Right) c.keys[i].leftType = type;
      if (sides != HandleSides::Left) c.keys[i].rightType = type;
    }
    recalculateHandles(c);
    return {};
  });
}

std::unique_ptr<CurveCommand> setHandlePosition(size_t key, HandleSide side, glm::dvec2 p) {
  return command("Move handle", [=](Curve& c) -> Status {
    if (key >= c.keys.size())
      return Error{"key " + std::to_string(key) + " does not exist (the curve has " +
                   std::to_string(c.keys.size()) + " keys)"};
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      return Error{"a handle cannot move to a non-finite position"};
    Key& k = c.keys[key];
    const HandleType t = k.type(side);
    if (t == HandleType::Auto || t == HandleType::AutoClamped) {
      for (HandleSide s : {HandleSide::Left, HandleSide::Right})
        if (k.type(s) == HandleType::Auto || k.type(s) == HandleType::AutoClamped)
          k.type(s) = HandleType::Aligned;
    } else if (t == HandleType::Vector) {
      k.type(side) = HandleType::Free;
    }
    // A handle stays on its side of its key.
    const double x = side == HandleSide::Left ? std::min(p.x, k.time) : std::max(p.x, k.time);
    k.handle(side) = {x, p.y};
    recalculateHandles(c, HandleLead{key, side});
    return {};
  });
}

std::unique_ptr<CurveCommand> setInterpolation(KeySelection keys, Interpolation mode) {
  return command("Set interpolation", [keys = std::move(keys), mode](Curve& c) -> Status {
    Expected<KeySelection> sel = normalise(c, keys);
    if (!sel) return sel.error();
    for (size_t i : *sel) c.keys[i].interpolation = mode;
    recalculateHandles(c);
    return {};
  });
}

std::unique_ptr<CurveCommand> setExtrapolation(Extrapolation mode) {
  return command("Set extrapolation", [mode](Curve& c) -> Status {
    c.extrapolation = mode;
    recalculateHandles(c);
    return {};
  });
}

std::unique_ptr<CurveCommand> pasteKeys(CurveClipboard clipboard, double dt, double dv) {
  return command("Paste keys", [clip = std::move(clipboard), dt, dv](Curve& c) {
    return statusOf(pasteKeysInPlace(c, clip, dt, dv));
  });
}

}  // namespace mimic
