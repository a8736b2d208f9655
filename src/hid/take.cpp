#include "mimic/hid/take.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "mimic/anim/curve.h"

namespace mimic::hid {
namespace {

// Distance from p to the segment a-b in the (time, value) plane, measured in value: the
// vertical error of the linear curve, which is what the tolerance bounds.
double verticalError(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  if (b.x == a.x) return std::abs(p.y - a.y);
  const double t = (p.x - a.x) / (b.x - a.x);
  return std::abs(p.y - (a.y + t * (b.y - a.y)));
}

glm::dvec2 lerp(glm::dvec2 a, glm::dvec2 b, double s) {
  return a + s * (b - a);
}

// The punch-in key `k` cuts the Bezier segment it falls in: de Casteljau's split gives the key
// before it and `k` the handles that trace the old segment exactly, frozen as free handles so
// that no auto handle before the take moves when its neighbours change.
void splitBezierAt(Curve& curve, Key& k) {
  for (size_t i = 0; i + 1 < curve.keys.size(); ++i) {
    Key& a = curve.keys[i];
    if (!(a.time < k.time && k.time < curve.keys[i + 1].time)) continue;
    if (a.interpolation != Interpolation::Bezier) return;
    const BezierSegment seg = bezierSegment(curve, i);
    const double s = solveBezierTime(seg.p0.x, seg.p1.x, seg.p2.x, seg.p3.x, k.time);
    const glm::dvec2 q0 = lerp(seg.p0, seg.p1, s), q1 = lerp(seg.p1, seg.p2, s);
    const glm::dvec2 r0 = lerp(q0, q1, s);
    a.leftType = HandleType::Free;
    a.rightType = HandleType::Free;
    a.right = q0;
    k.leftType = HandleType::Free;
    k.left = r0;
    return;
  }
}

}  // namespace

std::vector<size_t> reducePolyline(const std::vector<glm::dvec2>& points, double tolerance) {
  if (points.size() <= 2) {
    std::vector<size_t> all(points.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = i;
    return all;
  }
  std::vector<bool> keep(points.size(), false);
  keep.front() = keep.back() = true;
  // An explicit stack: a take of many thousand samples must not recurse that deep.
  std::vector<std::pair<size_t, size_t>> stack{{0, points.size() - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1.0;
    size_t at = a;
    for (size_t i = a + 1; i < b; ++i) {
      const double e = verticalError(points[i], points[a], points[b]);
      if (e > worst) {
        worst = e;
        at = i;
      }
    }
    if (worst > tolerance) {
      keep[at] = true;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
  std::vector<size_t> out;
  for (size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) out.push_back(i);
  return out;
}

void TakeRecorder::add(const std::string& target, double time, double value) {
  if (!channelTargetFromString(target) || !std::isfinite(time) || !std::isfinite(value)) return;
  std::vector<glm::dvec2>& s = samples_[target];
  if (!s.empty() && time < s.back().x) return;  // the playhead looped back: keep the first pass
  if (!s.empty() && s.back().x == time)
    s.back().y = value;
  else
    s.push_back({time, value});
}

std::unique_ptr<SceneTake> TakeRecorder::finish(const TakeOptions& options) {
  assert(options.tolerance > 0.0);
  auto take = std::make_unique<SceneTake>();
  take->punchIn_ = options.punchInSeconds;
  for (auto& [target, s] : samples_) {
    double lo = s[0].y, hi = s[0].y;
    for (const glm::dvec2& p : s) {
      lo = std::min(lo, p.y);
      hi = std::max(hi, p.y);
    }
    const double tol = options.tolerance * std::max(hi - lo, 1e-9);
    std::vector<glm::dvec2> kept;
    for (size_t i : reducePolyline(s, tol)) kept.push_back(s[i]);
    take->keys_[target] = kept.size();
    take->samples_[target] = s.size();
    take->reduced_[target] = std::move(kept);
  }
  size_t total = 0;
  for (const auto& [t, n] : take->keys_) total += n;
  take->label_ = "record take (" + std::to_string(take->keys_.size()) + " channel" +
                 (take->keys_.size() == 1 ? "" : "s") + ", " + std::to_string(total) + " keys)";
  samples_.clear();
  return take;
}

Status SceneTake::apply(Scene& scene) {
  assert(!applied_);
  std::vector<Channel> channels = scene.channels;
  for (const auto& [name, keys] : reduced_) {
    if (keys.empty()) continue;
    const ChannelTarget target = *channelTargetFromString(name);
    auto it = std::find_if(channels.begin(), channels.end(),
                           [&](const Channel& c) { return c.target == target; });
    if (it == channels.end()) {
      channels.push_back(Channel{target, {}});
      it = channels.end() - 1;
    }
    Curve& curve = it->curve;
    const double t0 = keys.front().x, t1 = keys.back().x;
    std::vector<Key> merged;
    if (!curve.keys.empty() && punchIn_ > 0.0) {
      Key k;
      k.time = t0 - punchIn_;
      k.value = evaluateCurve(curve, k.time);
      k.interpolation = Interpolation::Linear;
      k.leftType = k.rightType = HandleType::Vector;
      splitBezierAt(curve, k);
      merged.push_back(k);
    }
    for (const Key& k : curve.keys)
      if (k.time < t0 - (punchIn_ > 0.0 ? punchIn_ : 0.0) || k.time > t1) merged.push_back(k);
    for (const glm::dvec2& p : keys) {
      Key k;
      k.time = p.x;
      k.value = p.y;
      k.interpolation = Interpolation::Linear;
      k.leftType = k.rightType = HandleType::Vector;
      merged.push_back(k);
    }
    std::stable_sort(merged.begin(), merged.end(),
                     [](const Key& a, const Key& b) { return a.time < b.time; });
    // The key just before the take leads into it in a straight line.
    for (size_t i = 0; i + 1 < merged.size(); ++i)
      if (merged[i + 1].time == t0 && merged[i].time < t0)
        merged[i].interpolation = Interpolation::Linear;
    curve.keys = std::move(merged);
    recalculateHandles(curve);
    if (Status s = validateCurve(curve); !s)
      return Error{"take on " + name + ": " + s.error().message};
  }
  if (Status s = validateScene(Scene{scene.face, scene.skin, scene.camera, scene.lights, scene.fps,
                                     scene.frameStart, scene.frameEnd, channels});
      !s)
    return Error{"take: " + s.error().message};
  before_ = std::move(scene.channels);
  scene.channels = std::move(channels);
  applied_ = true;
  return {};
}

void SceneTake::revert(Scene& scene) {
  assert(applied_);
  scene.channels = before_;
  applied_ = false;
}

}  // namespace mimic::hid
