// The mask editor's picking, dragging and overlay geometry (no GL, no ImGui).
#include "mimic/viewer/viewer_mask.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "mimic/viewer/transfer_session.h"

namespace mimic {

namespace {

// Squared distance from p to the segment ab, in pixels.
float segmentDistance2(glm::vec2 p, glm::vec2 a, glm::vec2 b) {
  const glm::vec2 ab = b - a;
  const float len2 = glm::dot(ab, ab);
  const float t = len2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
  const glm::vec2 d = a + t * ab - p;
  return glm::dot(d, d);
}

std::vector<ControlHandle> handlesIn(const WrinkleMask& mask, int i0, int i1, int j0, int j1) {
  std::vector<ControlHandle> out;
  const ControlGrid& g = mask.grid;
  i0 = std::max(i0, 0);
  j0 = std::max(j0, 0);
  i1 = std::min(i1, g.nu - 1);
  j1 = std::min(j1, g.nv - 1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) out.push_back({i, j, glm::vec3(g.at(i, j))});
  return out;
}

// An orthonormal pair perpendicular to the unit vector a.
void perpendiculars(const glm::dvec3& a, glm::dvec3& e1, glm::dvec3& e2) {
  const glm::dvec3 any = std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  e1 = glm::normalize(glm::cross(a, any));
  e2 = glm::cross(a, e1);
}

}  // namespace

MaskPick pickMaskElement(const Camera& camera, int width, int height, glm::vec2 pixel,
                         const std::vector<std::vector<glm::vec3>>& wrinkleLines,
                         const std::vector<ControlHandle>& handles, float radiusPixels) {
  MaskPick pick;
  const float limit = radiusPixels * radiusPixels;
  float best = limit;
  for (const ControlHandle& h : handles) {
    const std::optional<glm::vec3> p = projectToPixel(camera, width, height, h.position);
    if (!p) continue;
    const glm::vec2 d = glm::vec2(*p) - pixel;
    const float d2 = glm::dot(d, d);
    if (d2 <= best) {
      best = d2;
      pick.kind = MaskPick::Kind::ControlPoint;
      pick.i = h.i;
      pick.j = h.j;
    }
  }
  if (pick.kind == MaskPick::Kind::None) {
    for (size_t w = 0; w < wrinkleLines.size(); ++w) {
      std::optional<glm::vec3> previous;
      for (const glm::vec3& world : wrinkleLines[w]) {
        const std::optional<glm::vec3> p = projectToPixel(camera, width, height, world);
        // A point behind the eye breaks the line there.
        if (p) {
          const float d2 = previous ? segmentDistance2(pixel, glm::vec2(*previous), glm::vec2(*p))
                                    : glm::dot(glm::vec2(*p) - pixel, glm::vec2(*p) - pixel);
          if (d2 <= best) {
            best = d2;
            pick.kind = MaskPick::Kind::Wrinkle;
            pick.wrinkle = int(w);
          }
        }
        previous = p;
      }
    }
  }
  if (pick.kind != MaskPick::Kind::None) pick.distancePixels = std::sqrt(best);
  return pick;
}

glm::dvec3 dragInViewPlane(const Camera& camera, int width, int height, const glm::dvec3& start,
                           glm::vec2 fromPixel, glm::vec2 toPixel) {
  const glm::dvec3 eye(camera.eye);
  const glm::dvec3 forward = glm::normalize(glm::dvec3(camera.target) - eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(camera.up)));
  const glm::dvec3 up = glm::cross(right, forward);
  const double depth = glm::dot(start - eye, forward);
  const double tanHalf = std::tan(0.5 * glm::radians(double(camera.fovYDegrees)));
  const double aspect = double(width) / double(std::max(height, 1));
  // One pixel at this depth, in mm: the view's height there over the image's height.
  const double dxNdc = 2.0 * double(toPixel.x - fromPixel.x) / double(width);
  const double dyNdc = -2.0 * double(toPixel.y - fromPixel.y) / double(height);
  return start + depth * tanHalf * (aspect * dxNdc * right + dyNdc * up);
}

glm::dvec3 surfaceNormalAt(const TriMesh& mesh, uint32_t triangle, const glm::dvec3& weights) {
  const auto [a, b, c] = mesh.triangles[triangle];
  if (mesh.normals.size() == mesh.positions.size()) {
    const glm::dvec3 n = weights.x * glm::dvec3(mesh.normals[a]) +
                         weights.y * glm::dvec3(mesh.normals[b]) +
                         weights.z * glm::dvec3(mesh.normals[c]);
    if (glm::length(n) > 1e-12) return glm::normalize(n);
  }
  const glm::dvec3 pa(mesh.positions[a]), pb(mesh.positions[b]), pc(mesh.positions[c]);
  const glm::dvec3 n = glm::cross(pb - pa, pc - pa);
  return glm::length(n) > 0.0 ? glm::normalize(n) : glm::dvec3(0.0, 0.0, 1.0);
}

double surfaceOffset(const TriMesh& mesh, const TriangleBvh& bvh, const glm::dvec3& p) {
  const SurfacePointQuery q = bvh.closestPoint(p);
  const auto [ia, ib, ic] = mesh.triangles[q.triangle];
  const glm::dvec3 a(mesh.positions[ia]), b(mesh.positions[ib]), c(mesh.positions[ic]);
  // Barycentric weights of the closest point (Ericson 3.4), for the interpolated normal.
  const glm::dvec3 v0 = b - a, v1 = c - a, v2 = q.point - a;
  const double d00 = glm::dot(v0, v0), d01 = glm::dot(v0, v1), d11 = glm::dot(v1, v1);
  const double d20 = glm::dot(v2, v0), d21 = glm::dot(v2, v1);
  const double den = d00 * d11 - d01 * d01;
  glm::dvec3 w(1.0 / 3.0);
  if (den > 0.0) {
    w.y = (d11 * d20 - d01 * d21) / den;
    w.z = (d00 * d21 - d01 * d20) / den;
    w.x = 1.0 - w.y - w.z;
  }
  const glm::dvec3 n = surfaceNormalAt(mesh, q.triangle, w);
  return glm::dot(p - q.point, n) < 0.0 ? -q.distance : q.distance;
}

SurfaceDrag dragOverSurface(const Camera& camera, int width, int height, const TriMesh& mesh,
                            const TriangleBvh& bvh, const glm::dvec3& start, double offset,
                            glm::vec2 fromPixel, glm::vec2 toPixel) {
  SurfaceDrag drag;
  const std::optional<RayHit> hit = pickSurface(bvh, camera, width, height, glm::dvec2(toPixel));
  if (!hit) {
    drag.position = dragInViewPlane(camera, width, height, start, fromPixel, toPixel);
    return drag;
  }
  drag.onSurface = true;
  drag.surfacePoint = hit->point;
  drag.position = hit->point + offset * surfaceNormalAt(mesh, hit->triangle, hit->barycentric);
  return drag;
}

std::vector<ControlHandle> controlRegionOfWrinkle(const WrinkleMask& mask, int wrinkle) {
  if (wrinkle < 0 || size_t(wrinkle) >= mask.wrinkles.size()) return {};
  const Wrinkle& w = mask.wrinkles[size_t(wrinkle)];
  // Knot k is control index k + 1; segment k uses control indices k .. k + 3.
  if (w.axis == IsoAxis::V) return handlesIn(mask, w.from, w.to + 2, w.line, w.line + 2);
  return handlesIn(mask, w.line, w.line + 2, w.from, w.to + 2);
}

std::vector<ControlHandle> controlRegionAround(const WrinkleMask& mask, int i, int j) {
  if (i < 0 || j < 0 || i >= mask.grid.nu || j >= mask.grid.nv) return {};
  return handlesIn(mask, i - 2, i + 2, j - 2, j + 2);
}

std::vector<std::vector<glm::vec3>> maskWrinkleLines(const WrinkleMask& mask, const MaskMesh& rest,
                                                     const std::vector<glm::vec3>& positions) {
  constexpr int kSamplesPerSegment = 8;  // wrinklePolyline's
  std::vector<std::vector<glm::vec3>> lines;
  for (const Wrinkle& w : mask.wrinkles) {
    const std::vector<glm::dvec3> rest3 = wrinklePolyline(mask, w, kSamplesPerSegment);
    std::vector<glm::vec3> line;
    for (size_t k = 0; k < rest3.size(); ++k) {
      // isoline()'s k-th sample: evenly spaced from `from` to `to` along the run.
      const double along = w.from + double(w.to - w.from) * double(k) / double(rest3.size() - 1);
      const glm::dvec2 uv =
          w.axis == IsoAxis::U ? glm::dvec2(w.line, along) : glm::dvec2(along, w.line);
      line.push_back(glm::vec3(rest3[k]) + poseDisplacementAt(rest, positions, uv));
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

glm::dvec2 controlPointUv(const WrinkleMask& mask, int i, int j) {
  const ControlGrid& g = mask.grid;
  return {std::clamp(i - 1, 0, g.patchesU()), std::clamp(j - 1, 0, g.patchesV())};
}

glm::vec3 poseDisplacementAt(const MaskMesh& rest, const std::vector<glm::vec3>& positions,
                             glm::dvec2 uv) {
  if (positions.size() != rest.mesh.positions.size() || rest.columns < 2 || rest.rows < 2)
    return glm::vec3(0.0f);
  return surfaceAtUv(rest, positions, uv) - surfaceAtUv(rest, rest.mesh.positions, uv);
}

void poseHandles(const WrinkleMask& mask, const MaskMesh& rest,
                 const std::vector<glm::vec3>& positions, std::vector<ControlHandle>& handles) {
  for (ControlHandle& h : handles)
    h.position += poseDisplacementAt(rest, positions, controlPointUv(mask, h.i, h.j));
}

Camera shiftedCamera(Camera camera, const glm::vec3& by) {
  camera.eye += by;
  camera.target += by;
  return camera;
}

glm::vec3 surfaceAtUv(const MaskMesh& rest, const std::vector<glm::vec3>& positions,
                      glm::dvec2 uv) {
  auto cell = [](const std::vector<double>& s, double x, int& k, double& t) {
    x = std::clamp(x, s.front(), s.back());
    k = int(std::upper_bound(s.begin(), s.end(), x) - s.begin()) - 1;
    k = std::clamp(k, 0, int(s.size()) - 2);
    const double span = s[size_t(k) + 1] - s[size_t(k)];
    t = span > 0.0 ? (x - s[size_t(k)]) / span : 0.0;
  };
  int c = 0, r = 0;
  double s = 0.0, t = 0.0;
  cell(rest.uSamples, uv.x, c, s);
  cell(rest.vSamples, uv.y, r, t);
  const glm::vec3 p00 = positions[rest.vertex(c, r)], p10 = positions[rest.vertex(c + 1, r)];
  const glm::vec3 p01 = positions[rest.vertex(c, r + 1)],
                  p11 = positions[rest.vertex(c + 1, r + 1)];
  const float fs = float(s), ft = float(t);
  return (1 - ft) * ((1 - fs) * p00 + fs * p10) + ft * ((1 - fs) * p01 + fs * p11);
}

void addMuscleAttachments(const MaskMesh& rest, const std::vector<glm::vec3>& positions,
                          const WrinkleMask& mask, RenderScene& scene,
                          const MuscleOverlayOptions& options) {
  const glm::dvec2 hi(rest.uSamples.back(), rest.vSamples.back());
  for (size_t a = 0; a < mask.actions.size(); ++a) {
    const glm::vec3 colour = paletteColor(a);
    for (const ForceField& f : mask.actions[a].fields) {
      const glm::vec3 origin = surfaceAtUv(rest, positions, f.origin);
      scene.markers.push_back({origin, colour, options.markerPixels, false});
      const bool hasInsertion = f.type == ForceType::Linear || f.type == ForceType::Sheet ||
                                f.type == ForceType::Jaw || f.type == ForceType::Line;
      if (hasInsertion) {
        const glm::vec3 insertion = surfaceAtUv(rest, positions, f.insertion);
        // The insertion is the smaller, white-cored disc; a thin line joins the two ends.
        scene.markers.push_back({insertion, glm::vec3(1.0f), options.markerPixels * 0.7f, false});
        Polyline fibre;
        const int steps = 12;
        for (int k = 0; k <= steps; ++k) {
          const double t = double(k) / steps;
          fibre.points.push_back(surfaceAtUv(rest, positions, glm::mix(f.origin, f.insertion, t)));
        }
        fibre.color = colour;
        fibre.widthPixels = 1.0f;
        scene.lines.push_back(std::move(fibre));
      }
      Polyline zone;
      zone.closed = true;
      zone.color = colour;
      zone.widthPixels = options.zoneWidthPixels;
      for (int k = 0; k < options.zoneSegments; ++k) {
        const double th = 2.0 * M_PI * double(k) / double(options.zoneSegments);
        const glm::dvec2 uv = f.zone.centre + f.zone.radii * glm::dvec2(std::cos(th), std::sin(th));
        zone.points.push_back(surfaceAtUv(rest, positions, glm::clamp(uv, glm::dvec2(0.0), hi)));
      }
      scene.lines.push_back(std::move(zone));
    }
  }
}

ForceOverlaySummary addForceArrows(const MaskMesh& rest, const std::vector<glm::vec3>& positions,
                                   const std::vector<glm::vec3>& forces, RenderScene& scene,
                                   const ForceOverlayOptions& options) {
  ForceOverlaySummary summary;
  if (forces.size() != positions.size()) return summary;
  const int stride = std::max(options.stride, 1);
  std::vector<float> magnitudes;
  for (int r = 0; r < rest.rows; r += stride)
    for (int c = 0; c < rest.columns; c += stride)
      if (const float m = glm::length(forces[rest.vertex(c, r)]); m > 0.0f) magnitudes.push_back(m);
  if (magnitudes.empty()) return summary;
  std::sort(magnitudes.begin(), magnitudes.end());
  summary.maxForce = magnitudes.back();
  // A few nodes under a muscle's peak would shrink every other arrow to a dot: the 90th
  // percentile gets the full length, and longer arrows are capped at 1.5 times it.
  const float reference = magnitudes[size_t(0.9 * double(magnitudes.size() - 1))];
  const float scale = options.arrowMillimetres / reference;
  const float cap = 1.5f * options.arrowMillimetres;
  for (int r = 0; r < rest.rows; r += stride)
    for (int c = 0; c < rest.columns; c += stride) {
      const uint32_t v = rest.vertex(c, r);
      glm::vec3 f = forces[v] * scale;
      if (glm::length(f) > cap) f *= cap / glm::length(f);
      const float length = glm::length(f);
      if (length < options.minimumFraction * options.arrowMillimetres) continue;
      const glm::vec3 tail = positions[v], tip = tail + f, dir = f / length;
      glm::vec3 side = glm::cross(dir, rest.mesh.normals[v]);
      side = glm::length(side) > 1e-6f ? glm::normalize(side) : glm::vec3(0.0f);
      const float head = 0.3f * length;
      Polyline shaft{{tail, tip}, options.color, options.widthPixels};
      Polyline tipLines{
          {tip - head * dir + 0.5f * head * side, tip, tip - head * dir - 0.5f * head * side},
          options.color,
          options.widthPixels};
      scene.lines.push_back(std::move(shaft));
      scene.lines.push_back(std::move(tipLines));
      ++summary.arrows;
    }
  return summary;
}

void addCylinderWire(const Cylinder& cylinder, const std::vector<glm::vec3>& points,
                     RenderScene& scene, const CylinderOverlayOptions& options) {
  if (points.empty() || !(cylinder.radius > 0.0)) return;
  const glm::dvec3 a = glm::normalize(cylinder.axis);
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  for (const glm::vec3& p : points) {
    const double t = glm::dot(glm::dvec3(p) - cylinder.origin, a);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  glm::dvec3 e1, e2;
  perpendiculars(a, e1, e2);
  auto at = [&](double t, double th) {
    return glm::vec3(cylinder.origin + t * a +
                     cylinder.radius * (std::cos(th) * e1 + std::sin(th) * e2));
  };
  const int rings = std::max(options.rings, 2);
  for (int k = 0; k < rings; ++k) {
    const double t = lo + (hi - lo) * double(k) / double(rings - 1);
    Polyline ring;
    ring.closed = true;
    ring.color = options.color;
    ring.widthPixels = options.widthPixels;
    for (int s = 0; s < options.ringSegments; ++s)
      ring.points.push_back(at(t, 2.0 * M_PI * double(s) / double(options.ringSegments)));
    scene.lines.push_back(std::move(ring));
  }
  for (int s = 0; s < options.rulings; ++s) {
    const double th = 2.0 * M_PI * double(s) / double(options.rulings);
    scene.lines.push_back({{at(lo, th), at(hi, th)}, options.color, options.widthPixels});
  }
  // The axis itself.
  scene.lines.push_back({{glm::vec3(cylinder.origin + lo * a), glm::vec3(cylinder.origin + hi * a)},
                         options.color,
                         options.widthPixels});
}

}  // namespace mimic
