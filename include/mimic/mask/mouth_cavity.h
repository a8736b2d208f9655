#pragma once
// The mouth's interior: a cavity surface behind the lips, and the face as mesh files carry it
// (the skin and the mouth as two parts with their own materials, mesh_io.h "Parts and
// materials").
//
// The cavity. Where the mask has a mouth opening (MaskMesh::mouth, the slit between rows
// `row` - 1 and `row`, columns firstColumn..lastColumn), the strip of quads the opening cut out
// of the skin is replaced by a pouch on the same rim: for each slit column c, a profile runs
// from the lower lip's edge vertex L_c = (c, row - 1) back into the head and up to the upper
// lip's edge vertex U_c = (c, row). With theta from 0 (at L_c) to pi (at U_c), at rest
//     P(theta) = L_c + (U_c - L_c) (1 - cos theta) / 2 + w_c (D sin theta b - H sin 2 theta up),
// D = depth x W, H = roof x W (W the mouth's width, corner to corner, mm), b the direction
// into the head (minus the rest skin's vector area, the sum of its triangles' area vectors,
// which the whole face's front dominates, square to the mouth line), up = (the right corner
// toward the left corner) x b, w_c = sqrt(1 - s_c^2) with s_c in [-1, 1] the column's place between
// the corners. So the pouch is D deep at the middle, its floor drops H below the lower lip and
// its roof rises H above the upper lip, and it closes on the skin's own vertical edge at each
// corner (w = 0 there: the corner columns have no vertex of their own, the profiles beside
// them fan out from the corner's two vertices). `rings` segments per half.
//
// Motion. The lower half (theta < pi/2) moves with the jaw, the upper half with the upper lip,
// as the skin's vertices move: each half follows the rigid motion (least squares, Kabsch)
// of its lip's three rows of skin between the corners (rows row - 1 .. row - 3 for the lower
// lip and the chin the jaw carries, row .. row + 2 for the upper lip), plus the motion of the
// column's lip vertex beyond that rigid motion, fading as (1 - 2 theta / pi)^2 from the lip
// (exactly the lip vertex at the rim, so the pouch never tears from the lips) to nothing at
// the back seam (theta = pi/2), which takes the mean of both halves: the pouch stretches
// as the jaw opens. `shade` darkens it toward the back (1 at the rim, backShade at depth D) for
// a renderer without shadows, where the back wall facing the camera would otherwise be lit as
// brightly as the lips.
//
// Numbering: the cavity's own vertices come after the skin's (index skinVertexCount() + i),
// column by column from the one beside the right corner to the one beside the left, 2 rings
// - 1 per column, each column's profile from the lower lip up; the
// triangles are counter-clockwise seen from inside the mouth (their normals face the air in
// the mouth, continuing the skin's outward side across the lips), in N + K numbering. No slit
// (no mouth corners, or TessellationOptions::mouthOpening off): an empty cavity.
//
// A face file holds the sprung mesh's vertices in the grid's order (MaskMesh: vertex (c, r) is
// c + columns * r, the order `mimic export-face`, `pose` and `bake` share) followed by the
// cavity's own vertices, the skin's triangles (MaskMesh::mesh.triangles), then the mouth's:
// the cavity's (or the strip, MaskMesh::mouthTriangles, without a cavity). The parts are
// "skin" (the renderer's default skin colour) and "mouth_interior" (dark, rough, the
// renderer's default InteriorSurface material), so a glTF viewer shows the opening dark
// between the lips; a mask without a mouth opening gives the skin part alone.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "mimic/geometry/mesh.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_tessellation.h"
#include "mimic/util/expected.h"

namespace mimic {

// Names of the two parts.
inline constexpr const char* kSkinMaterialName = "skin";
inline constexpr const char* kMouthInteriorMaterialName = "mouth_interior";

MeshMaterial skinMeshMaterial();
MeshMaterial mouthInteriorMeshMaterial();

struct MouthCavityOptions {
  double depth = 0.5;       // at the middle, of the mouth's width; (0, 2]
  double roof = 0.15;       // the roof's rise above the upper lip (and the floor's drop), of
                            // the width; [0, 1]
  int rings = 6;            // profile segments per half; 2..32
  double backShade = 0.15;  // the shade at full depth; (0, 1]
  Status validate() const;
};

class MouthCavity {
 public:
  // Error for bad options; an empty cavity when `rest` has no mouth slit.
  static Expected<MouthCavity> create(const MaskMesh& rest, const MouthCavityOptions& options = {});

  bool empty() const { return triangles_.empty(); }
  size_t skinVertexCount() const { return skinVertices_; }
  size_t vertexCount() const { return restPositions_.size(); }  // its own
  const std::vector<std::array<uint32_t, 3>>& triangles() const { return triangles_; }
  const std::vector<glm::vec3>& restPositions() const { return restPositions_; }
  const std::vector<glm::vec2>& uvs() const { return uvs_; }        // between its lips' (u, v)
  const std::vector<float>& shade() const { return shade_; }        // per own vertex, (0, 1]
  const std::vector<float>& lowerWeight() const { return lower_; }  // 1: moves with the jaw

  // Its own vertices' positions for the skin at `skin` (skinVertexCount() positions, rest or
  // moved), into `out` (resized).
  void place(std::span<const glm::vec3> skin, std::vector<glm::vec3>* out) const;
  // Its own vertices' unit normals (area-weighted over its triangles, facing into the mouth)
  // for `all`: the skin's positions followed by its own.
  std::vector<glm::vec3> normals(std::span<const glm::vec3> all) const;

 private:
  struct Half {
    std::vector<uint32_t> anchors;  // skin vertices whose rigid motion the half follows
    std::vector<glm::dvec3> anchorRest;
    glm::dvec3 restCentroid{0.0};
  };
  struct Rigid {
    glm::dmat3 rotation{1.0};
    glm::dvec3 restCentroid{0.0}, centroid{0.0};
    glm::dvec3 apply(const glm::dvec3& p) const { return rotation * (p - restCentroid) + centroid; }
  };
  Rigid fit(const Half& half, std::span<const glm::vec3> skin) const;

  size_t skinVertices_ = 0;
  std::vector<std::array<uint32_t, 3>> triangles_;
  std::vector<glm::vec3> restPositions_;
  std::vector<glm::vec2> uvs_;
  std::vector<float> shade_, lower_;
  std::vector<uint32_t> lip_;       // per own vertex: the lip vertex of its column and half
  std::vector<glm::vec3> lipRest_;  // and where it is at rest
  std::vector<float> follow_;       // per own vertex: how much of that lip vertex's own motion
  Half upper_, lowerHalf_;
};

struct FaceFile {
  TriMesh mesh;                 // the skin's vertices, then the skin's and the mouth's triangles
  std::vector<MeshPart> parts;  // skin, then mouth_interior when there is a mouth
  size_t mouthTriangles = 0;
};

// `skin`: the face's positions (and optionally normals and uvs), one per vertex of `rest`'s
// mesh, rest or posed; its triangles are ignored (the rest mesh's skin and mouth are used).
// With a non-empty `cavity` (made from `rest`) its vertices are appended, placed for `skin`
// (normals and uvs too when `skin` has them) and its triangles are the mouth's; otherwise the
// mouth is the strip.
FaceFile faceFile(const MaskMesh& rest, const TriMesh& skin, const MouthCavity* cavity = nullptr);

}  // namespace mimic
