#include "overlay_batch.h"

namespace mimic::gl {

namespace {

void appendLines(const RenderScene& scene, bool onTop, OverlayBatch* batch) {
  for (const Polyline& line : scene.lines) {
    if (line.alwaysOnTop != onTop || line.points.size() < 2) continue;
    const glm::vec3 color = srgbToLinear(line.color);
    const size_t n = line.points.size();
    const size_t segments = line.closed && n > 2 ? n : n - 1;
    for (size_t i = 0; i < segments; ++i) {
      batch->vertices.push_back({line.points[i], color, line.widthPixels});
      batch->vertices.push_back({line.points[(i + 1) % n], color, line.widthPixels});
    }
  }
}

void appendMarkers(const RenderScene& scene, bool onTop, OverlayBatch* batch) {
  for (const Marker& m : scene.markers)
    if (m.alwaysOnTop == onTop)
      batch->vertices.push_back({m.position, srgbToLinear(m.color), m.radiusPixels});
}

template <class Append>
OverlayRange appendRange(const RenderScene& scene, bool onTop, OverlayBatch* batch, Append f) {
  OverlayRange range;
  range.first = int(batch->vertices.size());
  f(scene, onTop, batch);
  range.count = int(batch->vertices.size()) - range.first;
  return range;
}

}  // namespace

OverlayBatch buildOverlayBatch(const RenderScene& scene) {
  OverlayBatch batch;
  for (int onTop = 0; onTop < 2; ++onTop)
    batch.lines[onTop] = appendRange(scene, onTop != 0, &batch, appendLines);
  for (int onTop = 0; onTop < 2; ++onTop)
    batch.markers[onTop] = appendRange(scene, onTop != 0, &batch, appendMarkers);
  return batch;
}

}  // namespace mimic::gl
