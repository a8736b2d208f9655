#pragma once
// The viewer's wrinkle-mask editor and its viewport overlays, as pure functions the Viewer
// calls (no GL, no ImGui), so that picking, dragging and the overlays' geometry are tested
// directly.
//
// Picking. pickMaskElement() projects the wrinkle isolines (polylines) and the control-point
// handles with the viewport's camera and returns the nearest within `radiusPixels` of the
// cursor, distance measured to the projected polyline's segments. A handle within the radius
// wins over any wrinkle (handles are small targets drawn over the lines). Points behind the eye
// are skipped. Pixels: the viewport's, origin top left (camera.h's convention).
//
// Dragging. dragInViewPlane() moves a world point so that its projection follows the cursor
// from one pixel to another, keeping its depth: the displacement lies in the plane through the
// point parallel to the image plane.
//
// Dragging over the surface. A control point is dragged over the face the mask tessellates at
// rest (MaskMesh::mesh): the control points live in rest space and the face a pose deforms is
// computed from them, so a rest-space point must be placed on the rest-space surface (on a
// posed face, see "Posed display" below). The
// Cardinal surface interpolates its inner control points, so most sit on the face (offset 0),
// but an edited or transferred mask (and the grid's border, which is not interpolated) may sit
// off it: surfaceOffset() measures the signed distance along the surface normal when the drag
// starts, and dragOverSurface() keeps it. dragOverSurface() casts the cursor's ray at the
// surface (pickSurface, the transfer panel's picking); on a hit the point goes to
// hit + offset * normal, the normal interpolated from the mesh's vertex normals (the face
// normal where the mesh has none), so the point glides without jumps at triangle edges. Where
// the ray misses (past the silhouette) it falls back to dragInViewPlane() from the drag's start,
// so the point stays under the cursor and is never lost.
//
// Posed display. The control points, the rest face and the isolines a drag previews live in
// rest space, but the viewport shows the face as the pose (and the wrinkle bulges) carry it, so
// each is drawn shifted by the displayed face's displacement from rest at its (u, v):
// poseDisplacementAt(), bilinear over the sprung grid as surfaceAtUv() (zero where the two
// meshes differ in size, as while a new face is being built). A control point's (u, v) is its
// knot, controlPointUv(): control (i, j) is knot (i - 1, j - 1), clamped to the domain for the
// border ring, which the surface does not interpolate. A drag on a posed face moves the rest
// point over the rest surface shifted by the dragged point's displacement (dragOverSurface()
// with the camera shifted the other way), so the drawn handle stays under the cursor and the
// edit still lands in rest space.
//
// Control region. The Cardinal surface over knot segment k of an axis depends on control
// indices k .. k + 3, and knot k is control index k + 1; controlRegion() lists the handles
// whose moves reshape a wrinkle (its run and the rows either side of its line), or the 5 x 5
// neighbourhood of a control point.
//
// Overlays (added to a RenderScene; positions are the displayed mesh's, so they follow the
// deformed face): muscle attachments (origin and insertion discs per force field, each action
// in its palette colour; zones as ellipse outlines in (u, v) mapped onto the face), force
// vectors (the MuscleRig's sparse forces at the current amplitudes on a subsampled grid, as
// arrows scaled by the 90th percentile of their magnitudes; the jaw's rotation is geometry, not a
// force, and is not drawn), and the fitted cylinder (fitCylinder on the rest face, drawn as
// rings and rulings over the face's extent along the axis).
//
// Units: mm; uv in the mask's knot parameters.

#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mimic/geometry/bvh.h"
#include "mimic/geometry/cylinder_fit.h"
#include "mimic/geometry/mesh.h"
#include "mimic/mask/mask_tessellation.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/render/camera.h"
#include "mimic/render/render_scene.h"
#include "mimic/sim/muscle_rig.h"

namespace mimic {

struct ControlHandle {
  int i = 0, j = 0;  // control grid indices
  glm::vec3 position{0.0f};
};

struct MaskPick {
  enum class Kind { None, Wrinkle, ControlPoint };
  Kind kind = Kind::None;
  int wrinkle = -1;  // index into the lines given, for Kind::Wrinkle
  int i = -1, j = -1;
  float distancePixels = 0.0f;
};

MaskPick pickMaskElement(const Camera& camera, int width, int height, glm::vec2 pixel,
                         const std::vector<std::vector<glm::vec3>>& wrinkleLines,
                         const std::vector<ControlHandle>& handles, float radiusPixels);

glm::dvec3 dragInViewPlane(const Camera& camera, int width, int height, const glm::dvec3& start,
                           glm::vec2 fromPixel, glm::vec2 toPixel);

// The unit normal of `mesh` at barycentric `weights` of `triangle`: the vertex normals
// interpolated when the mesh has them, else the triangle's own normal.
glm::dvec3 surfaceNormalAt(const TriMesh& mesh, uint32_t triangle, const glm::dvec3& weights);

// The signed distance of p from the surface (bvh built from mesh): positive on the side its
// normals point to.
double surfaceOffset(const TriMesh& mesh, const TriangleBvh& bvh, const glm::dvec3& p);

struct SurfaceDrag {
  glm::dvec3 position{0.0};      // where the dragged point goes
  bool onSurface = false;        // the ray met the surface; false: the view-plane fallback
  glm::dvec3 surfacePoint{0.0};  // the ray's hit (onSurface), under the cursor
};

// `start`: the point when the drag began at `fromPixel` (viewport pixels), `offset` its
// surfaceOffset() then; the cursor is now at `toPixel`.
SurfaceDrag dragOverSurface(const Camera& camera, int width, int height, const TriMesh& mesh,
                            const TriangleBvh& bvh, const glm::dvec3& start, double offset,
                            glm::vec2 fromPixel, glm::vec2 toPixel);

// Handles of the region a wrinkle (index into mask.wrinkles) or a control point (i, j) shapes,
// positions from the mask's grid. An out-of-range index gives an empty list.
std::vector<ControlHandle> controlRegionOfWrinkle(const WrinkleMask& mask, int wrinkle);
std::vector<ControlHandle> controlRegionAround(const WrinkleMask& mask, int i, int j);

// Every wrinkle's isoline on the mask surface (the cheap preview while a point is dragged),
// each sample shifted by poseDisplacementAt() at its (u, v).
std::vector<std::vector<glm::vec3>> maskWrinkleLines(const WrinkleMask& mask, const MaskMesh& rest,
                                                     const std::vector<glm::vec3>& positions);

// See "Posed display" above. Units: mm.
glm::dvec2 controlPointUv(const WrinkleMask& mask, int i, int j);
glm::vec3 poseDisplacementAt(const MaskMesh& rest, const std::vector<glm::vec3>& positions,
                             glm::dvec2 uv);
// The handles shifted by the displacement at their knots.
void poseHandles(const WrinkleMask& mask, const MaskMesh& rest,
                 const std::vector<glm::vec3>& positions, std::vector<ControlHandle>& handles);
// The camera moved by `by` (eye and target): what it sees of p, the shifted camera sees of
// p - by.
Camera shiftedCamera(Camera camera, const glm::vec3& by);

// The displayed position of the surface point with parameters uv: bilinear over the sprung
// grid cell holding uv (clamped to the domain).
glm::vec3 surfaceAtUv(const MaskMesh& rest, const std::vector<glm::vec3>& positions, glm::dvec2 uv);

struct MuscleOverlayOptions {
  float markerPixels = 5.0f;
  int zoneSegments = 48;
  float zoneWidthPixels = 1.5f;
};
void addMuscleAttachments(const MaskMesh& rest, const std::vector<glm::vec3>& positions,
                          const WrinkleMask& mask, RenderScene& scene,
                          const MuscleOverlayOptions& options = {});

struct ForceOverlayOptions {
  int stride = 6;  // every stride-th sprung grid column and row
  // Length of an arrow at the 90th percentile of the drawn forces (the longest are capped at
  // 1.5 times this, so a peak does not shrink every other arrow to a dot).
  float arrowMillimetres = 8.0f;
  float minimumFraction = 0.05f;  // shorter arrows (of arrowMillimetres) are left out
  glm::vec3 color{1.0f, 0.45f, 0.1f};
  float widthPixels = 2.0f;
};
struct ForceOverlaySummary {
  size_t arrows = 0;
  double maxForce = 0.0;  // g mm/s^2, the largest drawn force before scaling
};
ForceOverlaySummary addForceArrows(const MaskMesh& rest, const std::vector<glm::vec3>& positions,
                                   const std::vector<glm::vec3>& forces, RenderScene& scene,
                                   const ForceOverlayOptions& options = {});

struct CylinderOverlayOptions {
  int rings = 7;
  int rulings = 24;
  int ringSegments = 64;
  glm::vec3 color{0.35f, 0.85f, 1.0f};
  float widthPixels = 1.2f;
};
// Rings span the points' extent along the axis.
void addCylinderWire(const Cylinder& cylinder, const std::vector<glm::vec3>& points,
                     RenderScene& scene, const CylinderOverlayOptions& options = {});

// The viewer's editing state (not part of the document: the selection and a drag in progress).
struct MaskEditorState {
  bool editing = false;          // clicks pick control points, left drags on one move it
  int pointI = -1, pointJ = -1;  // the selected control point, -1: none
  bool dragging = false;
  glm::dvec3 dragStart{0.0}, dragPosition{0.0};
  glm::vec2 dragPixel{0.0f};         // window pixels
  glm::vec2 dragGrab{0.0f};          // the press's pixel minus the handle's
  double dragOffset = 0.0;           // the point's surfaceOffset() when the drag began
  glm::vec3 dragDisplacement{0.0f};  // the pose's displacement at the point (Posed display)
  // The rest face's BVH for dragging over it, built on the first drag after a mask revision.
  std::optional<TriangleBvh> surface;
  uint64_t surfaceRevision = ~uint64_t(0);
  uint64_t builtMaskRevision = 0;  // the mask revision the rig was built from
  std::optional<CylinderFitSummary> cylinder;
  uint64_t cylinderRevision = ~uint64_t(0);
  std::string cylinderError;
  // Panel fields.
  char renameBuffer[128] = {};
  int renameFor = -1;
  char newId[128] = "new_wrinkle";
  int newAxis = 1;  // 0 u, 1 v
  int newLine = 1, newFrom = 1, newTo = 4;
  int newKind = 0;  // 0 symmetric, 1 asymmetric
  int knotAxis = 1;
  double knotAt = 1.5;
  double emphasisEdit = 1.0;
  bool emphasisActive = false;
};

}  // namespace mimic
