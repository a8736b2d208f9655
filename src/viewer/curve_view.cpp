#include "mimic/viewer/curve_view.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <glm/common.hpp>

namespace mimic {

CurveView::CurveView(PixelRect plot, CurveRange range) : plot_(plot), range_(range) {
  assert(plot.width > 0.0f && plot.height > 0.0f);
  assert(range.t1 > range.t0 && range.v1 > range.v0);
}

float CurveView::x(double time) const {
  return plot_.x + float((time - range_.t0) / (range_.t1 - range_.t0) * plot_.width);
}

float CurveView::y(double value) const {
  return plot_.y + plot_.height -
         float((value - range_.v0) / (range_.v1 - range_.v0) * plot_.height);
}

glm::vec2 CurveView::toPixel(glm::dvec2 p) const {
  return {x(p.x), y(p.y)};
}

glm::dvec2 CurveView::toCurve(glm::vec2 pixel) const {
  return {range_.t0 + double(pixel.x - plot_.x) * timePerPixel(),
          range_.v0 + double(plot_.y + plot_.height - pixel.y) * valuePerPixel()};
}

glm::dvec2 CurveView::deltaToCurve(glm::vec2 pixels) const {
  return {double(pixels.x) * timePerPixel(), -double(pixels.y) * valuePerPixel()};
}

void CurveView::zoom(double timeFactor, double valueFactor, glm::vec2 pixel) {
  assert(timeFactor > 0.0 && valueFactor > 0.0);
  const glm::dvec2 c = toCurve(pixel);
  range_.t0 = c.x + (range_.t0 - c.x) / timeFactor;
  range_.t1 = c.x + (range_.t1 - c.x) / timeFactor;
  range_.v0 = c.y + (range_.v0 - c.y) / valueFactor;
  range_.v1 = c.y + (range_.v1 - c.y) / valueFactor;
}

void CurveView::pan(glm::vec2 pixels) {
  const glm::dvec2 d = deltaToCurve(pixels);
  range_.t0 -= d.x;
  range_.t1 -= d.x;
  range_.v0 -= d.y;
  range_.v1 -= d.y;
}

CurveRange frameRange(const std::vector<glm::dvec2>& points, double minTimeSpan,
                      double minValueSpan, double padding, const CurveRange& fallback) {
  assert(minTimeSpan > 0.0 && minValueSpan > 0.0 && padding >= 0.0);
  if (points.empty()) return fallback;
  glm::dvec2 lo = points.front(), hi = lo;
  for (const glm::dvec2& p : points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  // Pads each axis, then widens a span that is too small about its centre.
  const auto axis = [&](double a, double b, double minSpan, double* out0, double* out1) {
    const double pad = padding * (b - a);
    a -= pad;
    b += pad;
    if (b - a < minSpan) {
      const double mid = 0.5 * (a + b);
      a = mid - 0.5 * minSpan;
      b = mid + 0.5 * minSpan;
    }
    *out0 = a;
    *out1 = b;
  };
  CurveRange r;
  axis(lo.x, hi.x, minTimeSpan, &r.t0, &r.t1);
  axis(lo.y, hi.y, minValueSpan, &r.v0, &r.v1);
  return r;
}

bool handleShown(const Curve& curve, size_t key, HandleSide side) {
  assert(key < curve.keys.size());
  if (side == HandleSide::Right) return curve.keys[key].interpolation == Interpolation::Bezier;
  const size_t governing = key > 0 ? key - 1 : 0;
  return curve.keys[governing].interpolation == Interpolation::Bezier;
}

namespace {

float distance(glm::vec2 a, glm::vec2 b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

void consider(std::optional<CurvePick>* best, KeyRef ref, CurvePart part, float d, float radius) {
  if (d <= radius && (!*best || d < (*best)->distance)) *best = CurvePick{ref, part, d};
}

}  // namespace

std::optional<CurvePick> pickKey(const CurveView& view, const std::vector<const Curve*>& curves,
                                 glm::vec2 pixel, float radius) {
  std::optional<CurvePick> best;
  for (size_t c = 0; c < curves.size(); ++c) {
    if (!curves[c]) continue;
    for (size_t k = 0; k < curves[c]->keys.size(); ++k) {
      const Key& key = curves[c]->keys[k];
      consider(&best, {c, k}, CurvePart::Key, distance(view.toPixel({key.time, key.value}), pixel),
               radius);
    }
  }
  return best;
}

std::optional<CurvePick> pickHandle(const CurveView& view, const std::vector<const Curve*>& curves,
                                    const std::vector<KeyRef>& selected, glm::vec2 pixel,
                                    float radius) {
  std::optional<CurvePick> best;
  for (const KeyRef& ref : selected) {
    if (ref.curve >= curves.size() || !curves[ref.curve]) continue;
    const Curve& curve = *curves[ref.curve];
    if (ref.key >= curve.keys.size()) continue;
    const Key& key = curve.keys[ref.key];
    for (HandleSide side : {HandleSide::Left, HandleSide::Right}) {
      if (!handleShown(curve, ref.key, side)) continue;
      const CurvePart part =
          side == HandleSide::Left ? CurvePart::LeftHandle : CurvePart::RightHandle;
      consider(&best, ref, part, distance(view.toPixel(key.handle(side)), pixel), radius);
    }
  }
  return best;
}

std::vector<KeyRef> keysInBox(const CurveView& view, const std::vector<const Curve*>& curves,
                              glm::vec2 a, glm::vec2 b) {
  PixelRect box{std::min(a.x, b.x), std::min(a.y, b.y), std::abs(a.x - b.x), std::abs(a.y - b.y)};
  std::vector<KeyRef> inside;
  for (size_t c = 0; c < curves.size(); ++c) {
    if (!curves[c]) continue;
    for (size_t k = 0; k < curves[c]->keys.size(); ++k) {
      const Key& key = curves[c]->keys[k];
      if (box.contains(view.toPixel({key.time, key.value}))) inside.push_back({c, k});
    }
  }
  return inside;
}

double snapToFrame(double time, double fps) {
  assert(fps > 0.0);
  return std::round(time * fps) / fps;
}

}  // namespace mimic
