// The viewer's mask editor: picking and dragging maths, overlay geometry, mask edits through the
// document's one history (undo bit for bit, channels following renames and deletions, saving
// beside the scene), and the editor driven through the offscreen viewer as a user drives it.
#include "mimic/viewer/viewer_mask.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"
#include "mimic/render/png_io.h"
#include "mimic/viewer/viewer_document.h"
#include "mimic/viewer/viewer_host.h"
#include "mimic/viewer/viewer_script.h"
#include "viewer_test_support.h"

namespace mimic {
namespace {

std::filesystem::path tempDir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("viewer_mask_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Camera frontCamera() {
  Camera c;
  c.eye = {0.0f, 0.0f, 500.0f};
  c.target = {0.0f, 0.0f, 0.0f};
  c.fovYDegrees = 30.0f;
  return c;
}

int wrinkleIndex(const WrinkleMask& mask, const std::string& id) {
  for (size_t i = 0; i < mask.wrinkles.size(); ++i)
    if (mask.wrinkles[i].id == id) return int(i);
  return -1;
}

// --- Pure functions ---

TEST(MaskPicking, NearestLineOrHandleWithinTheRadius) {
  const Camera cam = frontCamera();
  const int w = 400, h = 300;
  // Two horizontal lines 40 mm apart, the upper at y = 20.
  const std::vector<std::vector<glm::vec3>> lines = {{{-50, 20, 0}, {50, 20, 0}},
                                                     {{-50, -20, 0}, {50, -20, 0}}};
  const glm::vec3 upper = *projectToPixel(cam, w, h, {10, 20, 0});
  // Between the line's vertices: the distance is to the segment, not to its ends.
  MaskPick p = pickMaskElement(cam, w, h, glm::vec2(upper) + glm::vec2(0, 4), lines, {}, 10);
  EXPECT_EQ(p.kind, MaskPick::Kind::Wrinkle);
  EXPECT_EQ(p.wrinkle, 0);
  EXPECT_NEAR(p.distancePixels, 4.0f, 0.01f);
  const glm::vec3 lower = *projectToPixel(cam, w, h, {0, -20, 0});
  EXPECT_EQ(pickMaskElement(cam, w, h, glm::vec2(lower) - glm::vec2(0, 3), lines, {}, 10).wrinkle,
            1);
  // Too far from both.
  const glm::vec3 middle = *projectToPixel(cam, w, h, {0, 0, 0});
  EXPECT_EQ(pickMaskElement(cam, w, h, glm::vec2(middle), lines, {}, 10).kind,
            MaskPick::Kind::None);
  // A handle within the radius wins over a nearer line.
  const std::vector<ControlHandle> handles = {{3, 7, {10, 24, 0}}, {4, 7, {30, 24, 0}}};
  const glm::vec3 handle = *projectToPixel(cam, w, h, {10, 24, 0});
  p = pickMaskElement(cam, w, h, glm::vec2(upper), lines, handles, 10);
  ASSERT_LT(glm::length(glm::vec2(handle) - glm::vec2(upper)), 10.0f);
  EXPECT_EQ(p.kind, MaskPick::Kind::ControlPoint);
  EXPECT_EQ(p.i, 3);
  EXPECT_EQ(p.j, 7);
  // A line behind the eye is not pickable.
  const std::vector<std::vector<glm::vec3>> behind = {{{-50, 0, 600}, {50, 0, 600}}};
  EXPECT_EQ(pickMaskElement(cam, w, h, glm::vec2(middle), behind, {}, 10).kind,
            MaskPick::Kind::None);
}

TEST(MaskPicking, DragInTheViewPlaneFollowsTheCursorAndKeepsDepth) {
  Camera cam = frontCamera();
  cam.eye = {120.0f, 80.0f, 400.0f};  // an oblique view
  const int w = 640, h = 480;
  const glm::dvec3 start(12.0, -7.0, 30.0);
  const glm::vec2 from = glm::vec2(*projectToPixel(cam, w, h, glm::vec3(start)));
  const glm::vec2 to = from + glm::vec2(37.0f, -22.0f);
  const glm::dvec3 moved = dragInViewPlane(cam, w, h, start, from, to);
  const glm::vec3 landed = *projectToPixel(cam, w, h, glm::vec3(moved));
  EXPECT_NEAR(landed.x, to.x, 0.02);
  EXPECT_NEAR(landed.y, to.y, 0.02);
  const glm::dvec3 forward = glm::normalize(glm::dvec3(cam.target - cam.eye));
  EXPECT_NEAR(glm::dot(moved - start, forward), 0.0, 1e-9) << "in the view plane";
  EXPECT_EQ(dragInViewPlane(cam, w, h, start, from, from), start);
}

// A UV sphere of radius r about the origin with radial vertex normals (the exact sphere's).
TriMesh uvSphere(float r, int slices, int stacks) {
  TriMesh m;
  for (int s = 0; s <= stacks; ++s)
    for (int k = 0; k < slices; ++k) {
      const double th = M_PI * s / stacks, ph = 2.0 * M_PI * k / slices;
      const glm::vec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      m.positions.push_back(r * n);
      m.normals.push_back(n);
    }
  auto at = [&](int s, int k) { return uint32_t(s * slices + (k % slices)); };
  for (int s = 0; s < stacks; ++s)
    for (int k = 0; k < slices; ++k) {
      // Outward (counter-clockwise seen from outside).
      if (s > 0) m.triangles.push_back({at(s, k), at(s, k + 1), at(s + 1, k)});
      if (s + 1 < stacks) m.triangles.push_back({at(s, k + 1), at(s + 1, k + 1), at(s + 1, k)});
    }
  return m;
}

TEST(MaskSurfaceDrag, APointGlidesOverTheSurfaceKeepingItsOffset) {
  constexpr int kSlices = 64, kStacks = 32;
  const TriMesh sphere = uvSphere(50.0f, kSlices, kStacks);
  Expected<TriangleBvh> bvh = TriangleBvh::build(sphere);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message;
  const Camera cam = frontCamera();
  const int w = 640, h = 480;
  // A vertex facing the camera, lifted 2 mm along its normal: on a convex mesh the vertex is
  // its closest point, so the offset is exactly 2 (to float rounding).
  const uint32_t v = uint32_t((kStacks / 2 - 3) * kSlices + kSlices / 4 + 2);
  ASSERT_GT(sphere.normals[v].z, 0.8f);
  const glm::dvec3 start = glm::dvec3(sphere.positions[v]) + 2.0 * glm::dvec3(sphere.normals[v]);
  const double offset = surfaceOffset(sphere, *bvh, start);
  EXPECT_NEAR(offset, 2.0, 1e-5);
  EXPECT_LT(surfaceOffset(sphere, *bvh,
                          glm::dvec3(sphere.positions[v]) - 2.0 * glm::dvec3(sphere.normals[v])),
            -1.9)
      << "inside is negative";
  const glm::vec2 from = glm::vec2(*projectToPixel(cam, w, h, glm::vec3(start)));
  // Across the face of the sphere, toward its rim: the point must curve back with the surface.
  for (const glm::vec2 d : {glm::vec2(60.0f, -25.0f), glm::vec2(-50.0f, 30.0f),
                            glm::vec2(0.0f, 75.0f), glm::vec2(0.0f, 0.0f)}) {
    const SurfaceDrag drag =
        dragOverSurface(cam, w, h, sphere, *bvh, start, offset, from, from + d);
    ASSERT_TRUE(drag.onSurface) << d.x << " " << d.y;
    EXPECT_LT(bvh->closestPoint(drag.surfacePoint).distance, 1e-9) << "the hit is on the mesh";
    const glm::vec3 under = *projectToPixel(cam, w, h, glm::vec3(drag.surfacePoint));
    EXPECT_NEAR(under.x, from.x + d.x, 0.01);
    EXPECT_NEAR(under.y, from.y + d.y, 0.01);
    // Off the surface by the offset along the interpolated normal: the distance to the facets
    // falls short of it by at most offset * (1 - cos a), a the largest angle between the
    // normals of one triangle's corners (2 pi / 64 here), 0.005 mm.
    const double tolerance = offset * (1.0 - std::cos(2.0 * M_PI / kSlices)) + 1e-6;
    EXPECT_NEAR(bvh->closestPoint(drag.position).distance, offset, tolerance);
    EXPECT_NEAR(glm::length(drag.position - drag.surfacePoint), offset, 1e-9);
    EXPECT_NEAR(surfaceOffset(sphere, *bvh, drag.position), offset, tolerance);
  }
  // Dragged toward the rim, the point leaves the view plane: it follows the sphere back.
  const SurfaceDrag rim =
      dragOverSurface(cam, w, h, sphere, *bvh, start, offset, from, from + glm::vec2(0, 75));
  EXPECT_LT(rim.position.z, start.z - 2.0) << "a view-plane drag keeps z";
}

TEST(MaskSurfaceDrag, PastTheSilhouetteItFallsBackToTheViewPlane) {
  const TriMesh sphere = uvSphere(50.0f, 32, 16);
  Expected<TriangleBvh> bvh = TriangleBvh::build(sphere);
  ASSERT_TRUE(bvh.ok());
  const Camera cam = frontCamera();
  const int w = 640, h = 480;
  const glm::dvec3 start(0.0, 0.0, 50.0);
  const glm::vec2 from = glm::vec2(*projectToPixel(cam, w, h, glm::vec3(start)));
  const glm::vec2 to(20.0f, 30.0f);  // the corner of the view: empty space
  const SurfaceDrag drag = dragOverSurface(cam, w, h, sphere, *bvh, start, 0.0, from, to);
  EXPECT_FALSE(drag.onSurface);
  EXPECT_EQ(drag.position, dragInViewPlane(cam, w, h, start, from, to));
  const glm::vec3 landed = *projectToPixel(cam, w, h, glm::vec3(drag.position));
  EXPECT_NEAR(landed.x, to.x, 0.02);
  EXPECT_NEAR(landed.y, to.y, 0.02);
}

TEST(MaskSurfaceDrag, WithoutVertexNormalsTheFaceNormalIsUsed) {
  TriMesh sphere = uvSphere(50.0f, 32, 16);
  sphere.normals.clear();
  for (uint32_t t = 0; t < sphere.triangles.size(); t += 37) {
    const auto [a, b, c] = sphere.triangles[t];
    const glm::dvec3 centre = (glm::dvec3(sphere.positions[a]) + glm::dvec3(sphere.positions[b]) +
                               glm::dvec3(sphere.positions[c])) /
                              3.0;
    const glm::dvec3 n = surfaceNormalAt(sphere, t, glm::dvec3(1.0 / 3.0));
    EXPECT_NEAR(glm::length(n), 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(n, glm::dvec3(sphere.positions[b]) - glm::dvec3(sphere.positions[a])), 0.0,
                1e-9);
    EXPECT_GT(glm::dot(n, glm::normalize(centre)), 0.95) << "outward, triangle " << t;
  }
}

TEST(MaskRegion, AWrinklesHandlesCoverItsRunAndLine) {
  const WrinkleMask& mask = referenceMask();
  const int f = wrinkleIndex(mask, "forehead_1");
  ASSERT_GE(f, 0);
  const Wrinkle& w = mask.wrinkles[size_t(f)];
  ASSERT_EQ(w.axis, IsoAxis::V);
  const std::vector<ControlHandle> region = controlRegionOfWrinkle(mask, f);
  EXPECT_EQ(region.size(), size_t(w.to + 2 - w.from + 1) * 3u);
  for (const ControlHandle& h : region) {
    EXPECT_GE(h.i, w.from);
    EXPECT_LE(h.i, w.to + 2);
    EXPECT_GE(h.j, w.line);
    EXPECT_LE(h.j, w.line + 2);
    const glm::vec3 grid(mask.grid.at(h.i, h.j));
    EXPECT_EQ(h.position, grid);
  }
  // Moving a control point outside the region leaves the isoline as it was; inside, it moves.
  WrinkleMask edited = mask;
  edited.grid.at(w.from, w.line + 4) += glm::dvec3(0, 10, 0);
  EXPECT_EQ(wrinklePolyline(edited, w), wrinklePolyline(mask, w));
  edited = mask;
  edited.grid.at(w.from + 3, w.line + 1) += glm::dvec3(0, 10, 0);
  EXPECT_NE(wrinklePolyline(edited, w), wrinklePolyline(mask, w));
  EXPECT_TRUE(controlRegionOfWrinkle(mask, 999).empty());
  EXPECT_EQ(controlRegionAround(mask, 0, 0).size(), 9u) << "clamped at the corner";
  EXPECT_EQ(controlRegionAround(mask, 10, 10).size(), 25u);
  EXPECT_TRUE(controlRegionAround(mask, -1, 3).empty());
}

TEST(MaskOverlays, SurfaceAtUvIsExactAtSamplesAndBilinearBetween) {
  Expected<MaskMesh> rest = tessellateMask(referenceMask());
  ASSERT_TRUE(rest.ok());
  const std::vector<glm::vec3>& p = rest->mesh.positions;
  const int c = 7, r = 11;
  EXPECT_EQ(surfaceAtUv(*rest, p, {rest->uSamples[c], rest->vSamples[r]}), p[rest->vertex(c, r)]);
  const glm::dvec2 mid(0.5 * (rest->uSamples[c] + rest->uSamples[c + 1]), rest->vSamples[r]);
  const glm::vec3 expected = 0.5f * (p[rest->vertex(c, r)] + p[rest->vertex(c + 1, r)]);
  EXPECT_LT(glm::length(surfaceAtUv(*rest, p, mid) - expected), 1e-4f);
  // Outside the domain: clamped to the border.
  EXPECT_EQ(surfaceAtUv(*rest, p, {-5.0, -5.0}), p[rest->vertex(0, 0)]);
}

// The sprung-grid vertex that samples knot (a, b) exactly.
uint32_t knotVertex(const MaskMesh& m, int a, int b) {
  const auto at = [](const std::vector<double>& s, int k) {
    return int(std::find(s.begin(), s.end(), double(k)) - s.begin());
  };
  const int c = at(m.uSamples, a), r = at(m.vSamples, b);
  EXPECT_LT(c, m.columns);
  EXPECT_LT(r, m.rows);
  return m.vertex(c, r);
}

TEST(MaskPosedDisplay, HandlesAndPreviewLinesFollowTheDisplayedFace) {
  const WrinkleMask& mask = referenceMask();
  Expected<MaskMesh> rest = tessellateMask(mask);
  ASSERT_TRUE(rest.ok());
  const std::vector<glm::vec3>& p0 = rest->mesh.positions;
  const ControlGrid& g = mask.grid;
  // Control (i, j) is knot (i - 1, j - 1); the border ring takes its nearest knot.
  EXPECT_EQ(controlPointUv(mask, 5, 9), glm::dvec2(4, 8));
  EXPECT_EQ(controlPointUv(mask, 0, 0), glm::dvec2(0, 0));
  EXPECT_EQ(controlPointUv(mask, g.nu - 1, g.nv - 1), glm::dvec2(g.patchesU(), g.patchesV()));
  // At rest nothing moves; a translated face moves every handle and line by the translation.
  EXPECT_EQ(poseDisplacementAt(*rest, p0, {3.3, 7.6}), glm::vec3(0.0f));
  const glm::vec3 shift(3.0f, -2.0f, 5.0f);
  std::vector<glm::vec3> moved = p0;
  for (glm::vec3& p : moved) p += shift;
  EXPECT_LT(glm::length(poseDisplacementAt(*rest, moved, {3.3, 7.6}) - shift), 1e-4f);
  // A displacement that varies over the face: an inner control point is carried exactly as the
  // vertex at its knot (the tessellation samples every knot), a border one as its nearest knot's.
  std::vector<glm::vec3> posed = p0;
  for (size_t v = 0; v < posed.size(); ++v)
    posed[v] += glm::vec3(0.0f, 0.05f * float(v % 97), -0.03f * float(v % 13));
  std::vector<ControlHandle> handles = {{7, 11, glm::vec3(g.at(7, 11))},
                                        {0, 4, glm::vec3(g.at(0, 4))}};
  poseHandles(mask, *rest, posed, handles);
  const uint32_t inner = knotVertex(*rest, 6, 10), border = knotVertex(*rest, 0, 3);
  EXPECT_LT(glm::length(handles[0].position - (glm::vec3(g.at(7, 11)) + posed[inner] - p0[inner])),
            1e-4f);
  EXPECT_LT(glm::length(handles[1].position - (glm::vec3(g.at(0, 4)) + posed[border] - p0[border])),
            1e-4f);
  // The preview lines: the mask's isolines at rest, shifted with the face.
  const std::vector<std::vector<glm::vec3>> atRest = maskWrinkleLines(mask, *rest, p0);
  const std::vector<std::vector<glm::vec3>> shifted = maskWrinkleLines(mask, *rest, moved);
  ASSERT_EQ(atRest.size(), mask.wrinkles.size());
  for (size_t w = 0; w < mask.wrinkles.size(); ++w) {
    const std::vector<glm::dvec3> line = wrinklePolyline(mask, mask.wrinkles[w]);
    ASSERT_EQ(atRest[w].size(), line.size());
    for (size_t k = 0; k < line.size(); ++k) {
      EXPECT_EQ(atRest[w][k], glm::vec3(line[k]));
      EXPECT_LT(glm::length(shifted[w][k] - (glm::vec3(line[k]) + shift)), 1e-4f);
    }
  }
  // The wrinkle's vertices are its isoline's knots: a line sample at a knot moves with the
  // vertex there.
  const Wrinkle& w0 = mask.wrinkles[0];
  const std::vector<std::vector<glm::vec3>> bent = maskWrinkleLines(mask, *rest, posed);
  const int a = w0.axis == IsoAxis::U ? w0.line : w0.from;
  const int b = w0.axis == IsoAxis::U ? w0.from : w0.line;
  const uint32_t v0 = knotVertex(*rest, a, b);
  EXPECT_LT(glm::length(bent[0][0] - (atRest[0][0] + posed[v0] - p0[v0])), 1e-4f);
  // A mesh of another size (a face being rebuilt) displaces nothing.
  EXPECT_EQ(poseDisplacementAt(*rest, std::vector<glm::vec3>(5), {1.0, 1.0}), glm::vec3(0.0f));
  // The shifted camera sees p - by where the camera saw p.
  const Camera cam = frontCamera();
  const glm::vec3 p(10.0f, -20.0f, 30.0f);
  const std::optional<glm::vec3> seen = projectToPixel(cam, 800, 600, p);
  const std::optional<glm::vec3> seenShifted =
      projectToPixel(shiftedCamera(cam, -shift), 800, 600, p - shift);
  ASSERT_TRUE(seen && seenShifted);
  EXPECT_LT(glm::length(glm::vec2(*seen) - glm::vec2(*seenShifted)), 1e-3f);
}

TEST(MaskOverlays, ForceArrowsPointAlongTheForces) {
  Expected<MaskMesh> rest = tessellateMask(referenceMask());
  ASSERT_TRUE(rest.ok());
  const std::vector<glm::vec3>& p = rest->mesh.positions;
  std::vector<glm::vec3> forces(p.size(), glm::vec3(0.0f));
  RenderScene none;
  EXPECT_EQ(addForceArrows(*rest, p, forces, none).arrows, 0u);
  EXPECT_TRUE(none.lines.empty());
  // One strong node and a field of equal weaker ones: the peak is capped, the rest read.
  ForceOverlayOptions o;
  o.stride = 4;
  for (int r = 0; r < rest->rows; r += o.stride)
    for (int c = 0; c < rest->columns; c += o.stride) forces[rest->vertex(c, r)] = {0, 2, 0};
  forces[rest->vertex(0, 0)] = {0, 0, 500};
  RenderScene scene;
  const ForceOverlaySummary s = addForceArrows(*rest, p, forces, scene, o);
  const size_t nodes = size_t((rest->rows + o.stride - 1) / o.stride) *
                       size_t((rest->columns + o.stride - 1) / o.stride);
  EXPECT_EQ(s.arrows, nodes);
  EXPECT_FLOAT_EQ(float(s.maxForce), 500.0f);
  ASSERT_EQ(scene.lines.size(), 2 * nodes) << "a shaft and a head each";
  float longest = 0.0f;
  for (size_t k = 0; k < scene.lines.size(); k += 2) {
    const glm::vec3 shaft = scene.lines[k].points[1] - scene.lines[k].points[0];
    longest = std::max(longest, glm::length(shaft));
    if (scene.lines[k].points[0] == p[rest->vertex(0, 0)]) continue;
    EXPECT_NEAR(shaft.y, o.arrowMillimetres, 1e-3) << "the 90th percentile gets the full length";
    EXPECT_NEAR(shaft.x, 0.0f, 1e-4);
  }
  EXPECT_NEAR(longest, 1.5f * o.arrowMillimetres, 1e-3) << "the peak is capped";
}

TEST(MaskOverlays, CylinderWireLiesOnTheCylinder) {
  Cylinder c;
  c.origin = {1, 2, -60};
  c.axis = {0, 2, 0.2};
  c.radius = 80;
  const std::vector<glm::vec3> points = {{0, -50, 10}, {0, 70, 10}, {20, 0, 15}};
  RenderScene scene;
  CylinderOverlayOptions o;
  addCylinderWire(c, points, scene, o);
  ASSERT_EQ(scene.lines.size(), size_t(o.rings + o.rulings + 1));
  const glm::dvec3 a = glm::normalize(c.axis);
  double lo = 1e9, hi = -1e9;
  for (size_t k = 0; k + 1 < scene.lines.size(); ++k)
    for (const glm::vec3& q : scene.lines[k].points) {
      const glm::dvec3 d = glm::dvec3(q) - c.origin;
      const double t = glm::dot(d, a);
      EXPECT_NEAR(glm::length(d - t * a), c.radius, 1e-3);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  // The rings span the points' extent along the axis.
  double plo = 1e9, phi = -1e9;
  for (const glm::vec3& q : points) {
    plo = std::min(plo, glm::dot(glm::dvec3(q) - c.origin, a));
    phi = std::max(phi, glm::dot(glm::dvec3(q) - c.origin, a));
  }
  EXPECT_NEAR(lo, plo, 1e-3);
  EXPECT_NEAR(hi, phi, 1e-3);
}

TEST(MaskOverlays, AttachmentsHaveAMarkerPerEndAndAZoneOutline) {
  const WrinkleMask& mask = referenceMask();
  Expected<MaskMesh> rest = tessellateMask(mask);
  ASSERT_TRUE(rest.ok());
  RenderScene scene;
  addMuscleAttachments(*rest, rest->mesh.positions, mask, scene);
  size_t fields = 0, ends = 0;
  for (const FacialAction& a : mask.actions)
    for (const ForceField& f : a.fields) {
      ++fields;
      ends += f.type == ForceType::Linear || f.type == ForceType::Sheet ||
              f.type == ForceType::Jaw || f.type == ForceType::Line;
    }
  EXPECT_EQ(scene.markers.size(), fields + ends);
  const size_t zones = size_t(std::count_if(scene.lines.begin(), scene.lines.end(),
                                            [](const Polyline& l) { return l.closed; }));
  EXPECT_EQ(zones, fields);
  // Every marker lies on the face (a tessellated surface point, within the face's box).
  const Aabb box = boundingBox(rest->mesh.positions);
  for (const Marker& m : scene.markers) {
    EXPECT_GE(m.position.x, box.min.x - 1e-3f);
    EXPECT_LE(m.position.x, box.max.x + 1e-3f);
  }
}

// --- The document: mask edits in the one history ---

ViewerDocument makeDocument(std::filesystem::path path = {}) {
  Expected<ViewerDocument> doc = ViewerDocument::create(Scene{}, referenceMask(), std::move(path));
  EXPECT_TRUE(doc.ok()) << (doc.ok() ? "" : doc.error().message);
  return std::move(*doc);
}

TEST(ViewerDocumentMask, EveryEditUndoesBitForBit) {
  ViewerDocument doc = makeDocument();
  const std::string original = serializeMask(doc.mask());
  const Pose pose = doc.pose();
  const uint64_t revision = doc.maskRevision();
  Wrinkle added;
  added.id = "chin_crease";
  added.axis = IsoAxis::V;
  added.line = 3;
  added.from = 15;
  added.to = 20;
  ASSERT_TRUE(doc.editMask(moveControlPoint(20, 30, {1.5, 42.25, 90.125})).ok());
  EXPECT_NE(doc.maskRevision(), revision);
  EXPECT_TRUE(doc.maskEdited());
  EXPECT_TRUE(doc.isDirty());
  ASSERT_TRUE(doc.editMask(insertKnotLine(IsoAxis::V, 20.5)).ok());
  EXPECT_EQ(doc.mask().grid.nv, referenceMask().grid.nv + 1);
  ASSERT_TRUE(doc.editMask(renameWrinkle("forehead_1", "brow_top")).ok());
  ASSERT_TRUE(doc.editMask(setWrinkleEmphasis("forehead_2", 2.5)).ok());
  ASSERT_TRUE(doc.editMask(deleteWrinkle("forehead_3")).ok());
  ASSERT_TRUE(doc.editMask(addWrinkle(added)).ok());
  const std::string edited = serializeMask(doc.mask());
  ASSERT_EQ(doc.pose().emphasis.size(), doc.mask().wrinkles.size());
  EXPECT_EQ(doc.pose().emphasis[size_t(wrinkleIndex(doc.mask(), "forehead_2"))], 2.5)
      << "the unkeyed pose follows the mask's new emphasis";
  for (int k = 0; k < 6; ++k) ASSERT_TRUE(doc.undo());
  EXPECT_EQ(serializeMask(doc.mask()), original);
  EXPECT_EQ(doc.pose(), pose);
  EXPECT_FALSE(doc.maskEdited());
  EXPECT_FALSE(doc.isDirty()) << "undoing back to the saved mask clears the flag";
  for (int k = 0; k < 6; ++k) ASSERT_TRUE(doc.redo());
  EXPECT_EQ(serializeMask(doc.mask()), edited);
}

TEST(ViewerDocumentMask, MaskAndSliderEditsInterleaveInOneHistory) {
  ViewerDocument doc = makeDocument();
  const std::string original = serializeMask(doc.mask());
  ASSERT_TRUE(doc.setAmplitude("jaw_open", 0.5).ok());
  ASSERT_TRUE(doc.editMask(renameWrinkle("forehead_1", "brow")).ok());
  ASSERT_TRUE(doc.setAmplitude("jaw_open", 0.9).ok());
  const std::vector<std::string> actions = doc.mask().actionIds();
  const size_t jaw =
      size_t(std::find(actions.begin(), actions.end(), "jaw_open") - actions.begin());
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.pose().amplitudes[jaw], 0.5);
  EXPECT_NE(doc.mask().findWrinkle("brow"), nullptr);
  EXPECT_EQ(doc.undoLabel(), "Rename wrinkle forehead_1");
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(serializeMask(doc.mask()), original);
  EXPECT_EQ(doc.pose().amplitudes[jaw], 0.5);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.pose().amplitudes[jaw], 0.0);
}

TEST(ViewerDocumentMask, ChannelsFollowRenamesAndDeletions) {
  ViewerDocument doc = makeDocument();
  const ChannelTarget f1{ChannelKind::Emphasis, "forehead_1"};
  ASSERT_TRUE(doc.insertKey(f1, 0.0, 2.0).ok());
  ASSERT_TRUE(doc.editMask(renameWrinkle("forehead_1", "brow")).ok());
  EXPECT_EQ(doc.scene().findChannel(f1), nullptr);
  ASSERT_NE(doc.scene().findChannel({ChannelKind::Emphasis, "brow"}), nullptr);
  EXPECT_EQ(doc.pose().emphasis[size_t(wrinkleIndex(doc.mask(), "brow"))], 2.0);
  ASSERT_TRUE(doc.editMask(deleteWrinkle("brow")).ok());
  EXPECT_TRUE(doc.scene().channels.empty());
  EXPECT_EQ(doc.pose().emphasis.size(), doc.mask().wrinkles.size());
  // The scene stays valid for its mask at every step.
  EXPECT_TRUE(
      validateSceneTargets(doc.scene(), doc.mask().actionIds(), doc.mask().wrinkleIds(), "s").ok());
  ASSERT_TRUE(doc.undo());
  ASSERT_TRUE(doc.undo());
  ASSERT_NE(doc.scene().findChannel(f1), nullptr);
  EXPECT_EQ(doc.pose().emphasis[size_t(wrinkleIndex(doc.mask(), "forehead_1"))], 2.0);
}

TEST(ViewerDocumentMask, RefusedEditsChangeNothing) {
  ViewerDocument doc = makeDocument();
  const std::string original = serializeMask(doc.mask());
  const uint64_t revision = doc.maskRevision();
  EXPECT_FALSE(doc.editMask(renameWrinkle("no_such", "x")).ok());
  EXPECT_FALSE(doc.editMask(renameWrinkle("forehead_1", "forehead_2")).ok());
  EXPECT_FALSE(doc.editMask(deleteWrinkle("no_such")).ok());
  EXPECT_FALSE(doc.editMask(moveControlPoint(99, 0, {0, 0, 0})).ok());
  EXPECT_FALSE(doc.editMask(setWrinkleEmphasis("forehead_1", 11.0)).ok());
  Wrinkle outside;
  outside.id = "off_the_grid";
  outside.line = 500;
  const Status st = doc.editMask(addWrinkle(outside));
  EXPECT_FALSE(st.ok());
  EXPECT_FALSE(doc.editMask(insertKnotLine(IsoAxis::U, 3.0)).ok()) << "a knot is already there";
  EXPECT_EQ(serializeMask(doc.mask()), original);
  EXPECT_EQ(doc.maskRevision(), revision);
  EXPECT_FALSE(doc.canUndo());
}

TEST(ViewerDocumentMask, AnEditedMaskIsSavedBesideTheSceneAndReloadsIdentically) {
  const std::filesystem::path dir = tempDir() / "save";
  std::filesystem::create_directories(dir);
  const std::filesystem::path scene = dir / "edited.mimic";
  ViewerDocument doc = makeDocument(scene);
  // Unedited: the scene keeps naming the built-in mask and no mask file is written.
  ASSERT_TRUE(doc.save().ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "edited.mask.json"));
  EXPECT_TRUE(doc.scene().face.mask.empty());
  ASSERT_TRUE(doc.editMask(renameWrinkle("forehead_1", "brow")).ok());
  ASSERT_TRUE(doc.editMask(deleteWrinkle("forehead_4")).ok());
  ASSERT_TRUE(doc.editMask(setWrinkleEmphasis("forehead_2", 1.75)).ok());
  ASSERT_TRUE(doc.editMask(moveControlPoint(12, 30, {-40.125, 55.5, 70.0625})).ok());
  ASSERT_TRUE(doc.isDirty());
  ASSERT_TRUE(doc.save().ok());
  EXPECT_FALSE(doc.isDirty());
  const std::filesystem::path maskFile = dir / "edited.mask.json";
  ASSERT_TRUE(std::filesystem::exists(maskFile));
  EXPECT_TRUE(std::filesystem::equivalent(doc.scene().face.mask, maskFile));
  Expected<ViewerDocument> back = ViewerDocument::open(scene);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(serializeMask(back->mask()), serializeMask(doc.mask()));
  EXPECT_EQ(back->mask().grid.at(12, 30), glm::dvec3(-40.125, 55.5, 70.0625));
  EXPECT_EQ(back->mask().findWrinkle("brow")->emphasis, referenceMask().wrinkles[0].emphasis);
  EXPECT_EQ(back->mask().findWrinkle("forehead_2")->emphasis, 1.75);
  EXPECT_EQ(back->mask().findWrinkle("forehead_4"), nullptr);
  EXPECT_FALSE(back->isDirty());
  // A second edit overwrites the scene's own mask file.
  ASSERT_TRUE(doc.editMask(renameWrinkle("brow", "brow_2")).ok());
  ASSERT_TRUE(doc.save().ok());
  EXPECT_NE(readText(maskFile).find("brow_2"), std::string::npos);
  // The built-in reference mask is untouched.
  EXPECT_NE(referenceMask().findWrinkle("forehead_1"), nullptr);
}

TEST(ViewerDocumentMask, SavingNeverOverwritesAnotherMaskFile) {
  const std::filesystem::path dir = tempDir() / "foreign";
  std::filesystem::create_directories(dir);
  const std::filesystem::path foreign = dir / "shot.mask.json";
  std::ofstream(foreign) << "someone else's file";
  ViewerDocument doc = makeDocument(dir / "shot.mimic");
  ASSERT_TRUE(doc.editMask(deleteWrinkle("forehead_4")).ok());
  const Status st = doc.save();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find(foreign.string()), std::string::npos) << st.error().message;
  EXPECT_EQ(readText(foreign), "someone else's file");
  EXPECT_FALSE(std::filesystem::exists(dir / "shot.mimic"));
  EXPECT_TRUE(doc.scene().face.mask.empty()) << "the scene still names the built-in mask";
  // Save as another name works.
  ASSERT_TRUE(doc.saveAs(dir / "take2.mimic").ok());
  EXPECT_TRUE(std::filesystem::exists(dir / "take2.mask.json"));
}

TEST(ViewerDocumentMask, ACopyKeepsTheEditedMaskBesideItAndChangesNothing) {
  const std::filesystem::path dir = tempDir() / "copy";
  std::filesystem::create_directories(dir / "state");
  const std::filesystem::path scene = dir / "user.mimic", copy = dir / "state" / "user-1.mimic";
  ViewerDocument doc = makeDocument(scene);
  ASSERT_TRUE(doc.saveCopy(copy).ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "state" / "user-1.mask.json")) << "nothing edited";
  ASSERT_TRUE(doc.editMask(renameWrinkle("forehead_1", "brow")).ok());
  ASSERT_TRUE(doc.editMask(moveControlPoint(12, 30, {-40.125, 55.5, 70.0625})).ok());
  ASSERT_TRUE(doc.saveCopy(copy).ok());
  EXPECT_EQ(doc.path(), scene);
  EXPECT_TRUE(doc.isDirty());
  EXPECT_TRUE(doc.scene().face.mask.empty());
  EXPECT_FALSE(std::filesystem::exists(scene));
  Expected<ViewerDocument> back = ViewerDocument::open(copy);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(serializeMask(back->mask()), serializeMask(doc.mask()));
  EXPECT_TRUE(
      std::filesystem::equivalent(back->scene().face.mask, dir / "state" / "user-1.mask.json"));
}

TEST(MaskEditorAutosave, AnEditedMaskIsAutosavedRecoveredAndSavedBesideTheScene) {
  const std::filesystem::path dir = tempDir() / "recovery";
  std::filesystem::create_directories(dir);
  const std::filesystem::path scene = dir / "take.mimic";
  ViewerOptions options;
  options.samples = 1;
  options.configDirectory = dir / "config";
  options.stateDirectory = dir / "state";
  std::string edited;
  {
    ViewerDocument doc = makeDocument(scene);
    ASSERT_TRUE(doc.save().ok());
    Expected<std::unique_ptr<OffscreenViewer>> host =
        OffscreenViewer::create(std::move(doc), 640, 480, options);
    if (!host) GTEST_SKIP() << "no EGL: " << host.error().message;
    Expected<Script> s =
        parseScript("rename-wrinkle forehead_1 brow\nmove-point 20 30 0 5 0\nautosave", "a");
    ASSERT_TRUE(s.ok());
    const ScriptSummary r = runScript(*s, **host);
    ASSERT_TRUE(r.ok) << r.message;
    edited = serializeMask((*host)->viewer().document().mask());
  }  // a crash: no save, no quit
  Expected<ViewerDocument> doc = ViewerDocument::open(scene);
  ASSERT_TRUE(doc.ok());
  Expected<std::unique_ptr<OffscreenViewer>> host =
      OffscreenViewer::create(std::move(*doc), 640, 480, options);
  ASSERT_TRUE(host.ok());
  ASSERT_TRUE((*host)->viewer().recoveryOffered());
  Expected<Script> s = parseScript("recover yes\nframes 1\nsave", "b");
  ASSERT_TRUE(s.ok());
  const ScriptSummary r = runScript(*s, **host);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(serializeMask((*host)->viewer().document().mask()), edited);
  Expected<ViewerDocument> back = ViewerDocument::open(scene);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(serializeMask(back->mask()), edited) << "the recovered mask edits were saved";
  EXPECT_TRUE(std::filesystem::equivalent(back->scene().face.mask, dir / "take.mask.json"));
}

// --- The editor in the offscreen viewer ---

constexpr int kWidth = 900, kHeight = 640;

class MaskEditorViewer : public SharedViewerSuite<MaskEditorViewer> {
 protected:
  static void SetUpTestSuite() {
    Expected<ViewerDocument> doc =
        ViewerDocument::create(Scene{}, referenceMask(), tempDir() / "viewer.mimic");
    ASSERT_TRUE(doc.ok());
    ViewerOptions options;
    open(std::move(doc), kWidth, kHeight, options, tempDir());
  }
  void SetUp() override {
    SharedViewerSuite::SetUp();
    if (IsSkipped()) return;
    original_ = serializeMask(referenceMask());
  }
  ScriptSummary run(const std::string& text) { return runScriptText(*host_, text); }
  // Window pixel of a world point in the viewport.
  glm::vec2 windowPixel(const glm::vec3& world) {
    const ViewerLayout& l = viewer().layout();
    const std::optional<glm::vec3> p =
        projectToPixel(viewer().viewportCamera(), l.viewportWidth, l.viewportHeight, world);
    EXPECT_TRUE(p.has_value());
    return p ? glm::vec2(p->x + float(l.viewportX), p->y + float(l.viewportY)) : glm::vec2(-1);
  }
  std::string at(glm::vec2 p) { return std::to_string(p.x) + " " + std::to_string(p.y); }

  std::string original_;
};

TEST_F(MaskEditorViewer, AClickSelectsTheWrinkleOrControlPointUnderIt) {
  ASSERT_TRUE(run("overlay timings off\nframes 1").ok);
  // The viewer's rig tessellates with the default options.
  Expected<MaskMesh> rest = tessellateMask(referenceMask());
  ASSERT_TRUE(rest.ok());
  const WrinkleVertices* f2 = rest->findWrinkle("forehead_2");
  ASSERT_NE(f2, nullptr);
  const glm::vec3 onLine =
      viewer().displayedMesh().positions[f2->vertices[f2->vertices.size() / 3]];
  ASSERT_TRUE(run("click " + at(windowPixel(onLine) + glm::vec2(0, 2))).ok);
  EXPECT_EQ(viewer().selectedWrinkle(), wrinkleIndex(referenceMask(), "forehead_2"));
  // Editing: the selected wrinkle's control points are handles, and a click picks one.
  const glm::vec3 handle(referenceMask().grid.at(20, 32));
  ASSERT_TRUE(run("mask-edit on\nclick " + at(windowPixel(handle) + glm::vec2(1, 1))).ok);
  EXPECT_EQ(viewer().maskEditor().pointI, 20);
  EXPECT_EQ(viewer().maskEditor().pointJ, 32);
  EXPECT_EQ(serializeMask(viewer().document().mask()), original_) << "a click edits nothing";
  EXPECT_FALSE(viewer().document().canUndo());
  ASSERT_TRUE(run("mask-edit off\nselect none").ok);
}

TEST_F(MaskEditorViewer, DraggingAControlPointMovesTheMaskAndTheFace) {
  ASSERT_TRUE(run("overlay timings off\nsettle\nframes 1").ok);
  const std::vector<glm::vec3> before = viewer().displayedMesh().positions;
  const int i = 22, j = 30;  // on the forehead, between the lines of forehead_1 and _2
  const glm::dvec3 start = referenceMask().grid.at(i, j);
  const glm::vec2 from = windowPixel(glm::vec3(start));
  const glm::vec2 to = from + glm::vec2(0.0f, -24.0f);
  // A real drag through ImGui: press on the handle, move, release.
  ASSERT_TRUE(run("mask-edit on\nselect-point " + std::to_string(i) + " " + std::to_string(j) +
                  "\ndrag " + at(from) + " " + at(to) + "\nframes 1")
                  .ok);
  const glm::dvec3 moved = viewer().document().mask().grid.at(i, j);
  EXPECT_GT(moved.y - start.y, 3.0) << "dragged up on screen moves the point up";
  const glm::vec2 landed = windowPixel(glm::vec3(moved));
  EXPECT_NEAR(landed.x, to.x, 0.5);
  EXPECT_NEAR(landed.y, to.y, 0.5);
  EXPECT_EQ(viewer().document().undoLabel(), "Move control point");
  // The face was rebuilt from the edited mask: skin near the point moved, far skin did not.
  const std::vector<glm::vec3>& after = viewer().displayedMesh().positions;
  ASSERT_EQ(after.size(), before.size());
  double nearMove = 0.0, farMove = 0.0;
  for (size_t v = 0; v < after.size(); ++v) {
    const double d = glm::length(glm::dvec3(before[v]) - start);
    const double m = glm::length(after[v] - before[v]);
    if (d < 6.0) nearMove = std::max(nearMove, m);
    if (d > 80.0) farMove = std::max(farMove, m);
  }
  EXPECT_GT(nearMove, 2.0);
  EXPECT_LT(farMove, 0.05);
  // Undo restores the mask bit for bit, and the face with it.
  ASSERT_TRUE(run("undo\nsettle\nframes 1").ok);
  EXPECT_EQ(serializeMask(viewer().document().mask()), original_);
  double back = 0.0;
  for (size_t v = 0; v < before.size(); ++v)
    back = std::max(back, double(glm::length(viewer().displayedMesh().positions[v] - before[v])));
  EXPECT_LT(back, 1e-4);
  ASSERT_TRUE(run("mask-edit off").ok);
}

TEST_F(MaskEditorViewer, ADragSlidesAControlPointOverTheFace) {
  ASSERT_TRUE(run("overlay timings off\nsettle\nframes 1").ok);
  Expected<MaskMesh> rest = tessellateMask(referenceMask());
  ASSERT_TRUE(rest.ok());
  Expected<TriangleBvh> face = TriangleBvh::build(rest->mesh);
  ASSERT_TRUE(face.ok());
  // On the forehead, dragged a long way up toward the hairline, where the head curves back.
  const int i = 22, j = 30;
  const glm::dvec3 start = referenceMask().grid.at(i, j);
  // The Cardinal surface interpolates its inner control points and the tessellation samples
  // every knot, so the point is a vertex of the face: off it by float rounding only.
  const double before = face->closestPoint(start).distance;
  EXPECT_LT(before, 1e-4);
  const glm::vec2 from = windowPixel(glm::vec3(start));
  const glm::vec2 to = from + glm::vec2(6.0f, -40.0f);
  ASSERT_TRUE(run("mask-edit on\nselect-point " + std::to_string(i) + " " + std::to_string(j) +
                  "\ndrag " + at(from) + " " + at(to) + "\nframes 1")
                  .ok);
  const glm::dvec3 moved = viewer().document().mask().grid.at(i, j);
  // On the face it was dragged over (the rest face before the edit), within the float
  // rounding of its vertices (1e-5 mm at 100 mm) on top of the starting offset.
  EXPECT_NEAR(face->closestPoint(moved).distance, before, 1e-3);
  EXPECT_GT(moved.y - start.y, 10.0);
  EXPECT_LT(moved.z - start.z, -2.0) << "it followed the forehead back, out of the view plane";
  const glm::vec2 landed = windowPixel(glm::vec3(moved));
  EXPECT_NEAR(landed.x, to.x, 0.5);
  EXPECT_NEAR(landed.y, to.y, 0.5);
  // The rebuilt face passes through the moved point again (it interpolates it).
  Expected<MaskMesh> edited = tessellateMask(viewer().document().mask());
  ASSERT_TRUE(edited.ok());
  Expected<TriangleBvh> editedFace = TriangleBvh::build(edited->mesh);
  ASSERT_TRUE(editedFace.ok());
  EXPECT_LT(editedFace->closestPoint(moved).distance, 1e-3);
  // Past the silhouette (the viewport's corner) the point stays under the cursor, in the view
  // plane.
  const ViewerLayout& l = viewer().layout();
  const glm::vec2 off(float(l.viewportX) + 8.0f, float(l.viewportY) + 8.0f);
  ASSERT_TRUE(run("drag-point " + std::to_string(i) + " " + std::to_string(j) + " " + at(off)).ok);
  const glm::dvec3 outside = viewer().document().mask().grid.at(i, j);
  const glm::vec2 outsidePixel = windowPixel(glm::vec3(outside));
  EXPECT_NEAR(outsidePixel.x, off.x, 0.5);
  EXPECT_NEAR(outsidePixel.y, off.y, 0.5);
  EXPECT_GT(editedFace->closestPoint(outside).distance, 5.0) << "off the face, in the air";
  // Undo restores the mask bit for bit.
  ASSERT_TRUE(run("undo\nundo\nframes 1").ok);
  EXPECT_EQ(serializeMask(viewer().document().mask()), original_);
  ASSERT_TRUE(run("mask-edit off").ok);
}

TEST_F(MaskEditorViewer, OnAPosedFaceHandlesSitOnTheSkinAndDragWithIt) {
  ASSERT_TRUE(run("overlay timings off\nslider jaw_open 1\nsettle\nframes 1").ok);
  Expected<MaskMesh> rest = tessellateMask(referenceMask());
  ASSERT_TRUE(rest.ok());
  Expected<TriangleBvh> face = TriangleBvh::build(rest->mesh);
  ASSERT_TRUE(face.ok());
  const std::vector<glm::vec3>& shown = viewer().displayedMesh().positions;
  ASSERT_EQ(shown.size(), rest->mesh.positions.size());
  // The inner control point the open jaw carries farthest on screen.
  const ControlGrid& g = referenceMask().grid;
  int bi = -1, bj = -1;
  glm::vec3 carried(0.0f);
  float farthest = 0.0f;
  for (int j = 1; j + 1 < g.nv; ++j)
    for (int i = 1; i + 1 < g.nu; ++i) {
      const uint32_t v = knotVertex(*rest, i - 1, j - 1);
      const glm::vec3 d = shown[v] - rest->mesh.positions[v];
      const glm::vec3 at(g.at(i, j));
      const float pixels = glm::length(windowPixel(at + d) - windowPixel(at));
      if (pixels > farthest) farthest = pixels, carried = d, bi = i, bj = j;
    }
  ASSERT_GT(glm::length(carried), 8.0f) << "the open jaw carries the chin's control points";
  ASSERT_GT(farthest, 20.0f) << "the test needs the posed handle far (in pixels) from its rest "
                                "place";
  const glm::dvec3 start = g.at(bi, bj);
  const glm::vec2 drawn = windowPixel(glm::vec3(start) + carried);
  // The handle is picked where it is drawn, on the posed skin.
  const std::string ij = std::to_string(bi) + " " + std::to_string(bj);
  ASSERT_TRUE(run("mask-edit on\nselect-point " + ij + "\nclick " + at(drawn)).ok);
  EXPECT_EQ(viewer().maskEditor().pointI, bi);
  EXPECT_EQ(viewer().maskEditor().pointJ, bj);
  // A real drag from it: the rest point glides over the rest face and the drawn handle (the
  // rest point carried by the pose) ends under the cursor.
  const double before = face->closestPoint(start).distance;
  const glm::vec2 to = drawn + glm::vec2(10.0f, -12.0f);
  ASSERT_TRUE(run("drag " + at(drawn) + " " + at(to) + "\nframes 1").ok);
  const glm::dvec3 moved = viewer().document().mask().grid.at(bi, bj);
  EXPECT_GT(glm::length(moved - start), 1.0);
  EXPECT_NEAR(face->closestPoint(moved).distance, before, 1e-3)
      << "the edit stays on the rest face";
  const glm::vec2 landed = windowPixel(glm::vec3(moved) + carried);
  EXPECT_NEAR(landed.x, to.x, 0.5);
  EXPECT_NEAR(landed.y, to.y, 0.5);
  ASSERT_TRUE(run("undo\nmask-edit off\nslider jaw_open 0\nsettle\nframes 1").ok);
  EXPECT_EQ(serializeMask(viewer().document().mask()), original_);
}

TEST_F(MaskEditorViewer, ScriptEditsSaveAndReload) {
  const std::filesystem::path scene = tempDir() / "script_edits.mimic";
  const ScriptSummary s =
      run("move-point 20 30 0 4 -1.5\nrename-wrinkle forehead_1 brow\nmask-emphasis brow 2\n"
          "delete-wrinkle forehead_4\nadd-wrinkle chin_crease v 3 15 20 asymmetric\n"
          "insert-knot u 21.5\nframes 1\nsave " +
          scene.string());
  ASSERT_TRUE(s.ok) << s.message;
  const WrinkleMask& m = viewer().document().mask();
  EXPECT_EQ(m.grid.nu, referenceMask().grid.nu + 1);
  EXPECT_EQ(m.findWrinkle("brow")->emphasis, 2.0);
  EXPECT_EQ(m.findWrinkle("chin_crease")->kind, BulgeKind::Asymmetric);
  EXPECT_EQ(viewer().displayedMesh().positions.size(), tessellateMask(m)->mesh.positions.size())
      << "the face was rebuilt from the mask with its new knot line";
  Expected<ViewerDocument> back = ViewerDocument::open(scene);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(serializeMask(back->mask()), serializeMask(m));
  ASSERT_TRUE(run("undo\nundo\nundo\nundo\nundo\nundo\nframes 1").ok);
  EXPECT_EQ(serializeMask(viewer().document().mask()), original_);
}

TEST_F(MaskEditorViewer, OverlaysChangeTheViewportOnly) {
  const std::filesystem::path dir = tempDir();
  ASSERT_TRUE(
      run("overlay timings off\noverlay wrinkles off\noverlay points off\n"
          "preset happiness_1\nsettle\nscreenshot " +
          (dir / "plain.png").string() + "\noverlay muscles on\nscreenshot " +
          (dir / "muscles.png").string() + "\noverlay muscles off\noverlay forces on\nscreenshot " +
          (dir / "forces.png").string() + "\noverlay forces off\noverlay cylinder on\nscreenshot " +
          (dir / "cylinder.png").string() + "\noverlay cylinder off\nmask-edit on\nscreenshot " +
          (dir / "grid.png").string())
          .ok);
  Expected<RgbaImage> plain = readPng(dir / "plain.png");
  ASSERT_TRUE(plain.ok());
  const ViewerLayout& l = viewer().layout();
  for (const char* name : {"muscles", "forces", "cylinder", "grid"}) {
    Expected<RgbaImage> shot = readPng(dir / (std::string(name) + ".png"));
    ASSERT_TRUE(shot.ok());
    EXPECT_GT(meanDifference(*plain, *shot, l.viewportX, l.viewportY, l.viewportX + l.viewportWidth,
                             l.viewportY + l.viewportHeight),
              0.3)
        << name << " draws in the viewport";
    // The Actions panel (left) and the timeline do not change.
    EXPECT_EQ(meanDifference(*plain, *shot, 0, l.viewportY + 40, int(l.leftWidth) - 12,
                             l.viewportY + l.viewportHeight),
              0.0)
        << name;
  }
  ASSERT_TRUE(viewer().fittedCylinder().has_value());
  const Cylinder& c = viewer().fittedCylinder()->cylinder;
  EXPECT_GT(std::abs(c.axis.y), 0.8) << "a face's cylinder stands upright";
  EXPECT_GT(c.radius, 40.0);
  EXPECT_LT(c.radius, 200.0);
  ASSERT_TRUE(run("mask-edit off\npreset neutral\nsettle\noverlay wrinkles on").ok);
}

TEST_F(MaskEditorViewer, BadMaskActionsNameTheLine) {
  ScriptSummary s = run("frames 1\ndelete-wrinkle no_such_wrinkle");
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(s.badInput);
  EXPECT_NE(s.message.find("test.script:2: delete-wrinkle: unknown wrinkle 'no_such_wrinkle'"),
            std::string::npos)
      << s.message;
  s = run("select-point 45 3");
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("test.script:1: select-point: control point (45, 3) is outside the "
                           "45x41 grid"),
            std::string::npos)
      << s.message;
  s = run("move-point 0 -2 1 1 1");
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("outside the 45x41 grid"), std::string::npos) << s.message;
  s = run("rename-wrinkle forehead_1 forehead_2");
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("already exists"), std::string::npos) << s.message;
  s = run("add-wrinkle w v 900 1 2");
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(s.badInput);
  EXPECT_EQ(serializeMask(viewer().document().mask()), original_);
  auto parseError = [](const std::string& text) {
    Expected<Script> sc = parseScript(text, "p.script");
    return sc.ok() ? std::string("(parsed)") : sc.error().message;
  };
  EXPECT_NE(parseError("add-wrinkle w x 1 2 3").find("p.script:1: add-wrinkle: the axis must be"),
            std::string::npos);
  EXPECT_NE(parseError("add-wrinkle w u 1 2 3 wavy").find("symmetric or asymmetric"),
            std::string::npos);
  EXPECT_NE(parseError("overlay muscle on").find("muscles"), std::string::npos);
  EXPECT_NE(parseError("move-point 1 2 3").find("takes 5 argument(s)"), std::string::npos);
}

}  // namespace
}  // namespace mimic
