#pragma once
// CurveView: the curve editor's geometry, without ImGui or GL, so that it can be tested alone:
// the mapping between curve space (time in seconds, value) and the editor's pixels, framing a
// set of points, zoom and pan, and the hit tests (the nearest key or handle under the cursor,
// the keys inside a box), plus snapping times to frames.
//
// Contract. Pixels are window pixels, x to the right, y down (ImGui's); the plot rectangle has
// a positive size. A CurveRange is non-empty (t1 > t0, v1 > v0): values grow upward on screen.
// Curves are passed as a list of pointers (the editor's shown channels, in order; a null entry
// is a channel without keys and is skipped); a KeyRef names a key by its index in that list
// and in its curve. Hit tests use Euclidean pixel distance and pick the nearest candidate
// within the radius (ties: the first in list order); a box test includes keys on its edges.
// A handle is shown (drawn and pickable) only for selected keys and only on a side whose
// segment is Bezier (handleShown).

#include <compare>
#include <cstddef>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>

#include "mimic/anim/curve.h"

namespace mimic {

struct PixelRect {
  float x = 0.0f, y = 0.0f, width = 1.0f, height = 1.0f;  // top left corner and size
  bool contains(glm::vec2 p) const {
    return p.x >= x && p.x <= x + width && p.y >= y && p.y <= y + height;
  }
};

// The visible part of curve space.
struct CurveRange {
  double t0 = 0.0, t1 = 1.0;  // seconds
  double v0 = 0.0, v1 = 1.0;
  bool operator==(const CurveRange&) const = default;
};

struct KeyRef {
  size_t curve = 0;  // index in the editor's list of shown curves
  size_t key = 0;
  auto operator<=>(const KeyRef&) const = default;
};

enum class CurvePart { Key, LeftHandle, RightHandle };

struct CurvePick {
  KeyRef ref;
  CurvePart part = CurvePart::Key;
  float distance = 0.0f;  // pixels
};

class CurveView {
 public:
  CurveView() = default;
  CurveView(PixelRect plot, CurveRange range);

  const PixelRect& plot() const { return plot_; }
  const CurveRange& range() const { return range_; }

  glm::vec2 toPixel(glm::dvec2 timeValue) const;
  glm::dvec2 toCurve(glm::vec2 pixel) const;
  float x(double time) const;
  float y(double value) const;
  double timePerPixel() const { return (range_.t1 - range_.t0) / plot_.width; }
  double valuePerPixel() const { return (range_.v1 - range_.v0) / plot_.height; }
  // A pixel offset as a curve-space offset (y down on screen is a lower value).
  glm::dvec2 deltaToCurve(glm::vec2 pixels) const;

  // Zooms by `factor` (> 1: closer) keeping the curve point under `pixel` fixed; time and
  // value zoom separately.
  void zoom(double timeFactor, double valueFactor, glm::vec2 pixel);
  // Moves the view so that the content follows a drag of `pixels`.
  void pan(glm::vec2 pixels);

 private:
  PixelRect plot_;
  CurveRange range_;
};

// The smallest range around `points` (time, value) grown by `padding` (a fraction of each
// span, each side), with spans of at least minTimeSpan / minValueSpan centred on the points.
// No points: `fallback`.
CurveRange frameRange(const std::vector<glm::dvec2>& points, double minTimeSpan,
                      double minValueSpan, double padding, const CurveRange& fallback);

// Whether a key's handle on `side` is shown: the key's right handle shapes its own segment,
// its left one the segment from the previous key (for the first key, its own interpolation
// decides, as it governs the linear extrapolation's slope).
bool handleShown(const Curve& curve, size_t key, HandleSide side);

// The nearest key within `radius` pixels of `pixel`.
std::optional<CurvePick> pickKey(const CurveView& view, const std::vector<const Curve*>& curves,
                                 glm::vec2 pixel, float radius);
// The nearest shown handle of the `selected` keys within `radius` pixels.
std::optional<CurvePick> pickHandle(const CurveView& view, const std::vector<const Curve*>& curves,
                                    const std::vector<KeyRef>& selected, glm::vec2 pixel,
                                    float radius);
// Every key whose (time, value) maps inside the box spanned by two corners (any order), in
// list order.
std::vector<KeyRef> keysInBox(const CurveView& view, const std::vector<const Curve*>& curves,
                              glm::vec2 cornerA, glm::vec2 cornerB);

// The time of the whole frame nearest to `time` (seconds), at `fps` > 0.
double snapToFrame(double time, double fps);

}  // namespace mimic
