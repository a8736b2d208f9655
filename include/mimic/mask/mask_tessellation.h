#pragma once
// Tessellation of a wrinkle mask into the sprung triangle mesh.
//
// The mesh is a regular grid in (u, v) (the paper needs a regular mesh: bulge tangents come
// from neighbouring points and the spring system must evolve evenly), graded so that it is
// finer around every knot line that carries a wrinkle: each axis gets its own sample
// positions, with a density of `samplesPerPatch` per patch raised `wrinkleRefinement` times
// within `refinementRadius` patches of a wrinkle line and blended linearly to the base density
// over another radius. Every knot is sampled exactly, so each wrinkle is a run of mesh
// vertices. Sampling and the quad diagonals are mirror-symmetric in u, so a left-right
// symmetric mask gives a mirror-symmetric mesh.
//
// Vertex (c, r) has index c + columns * r; uvs hold the mask's (u, v); normals are the
// surface's analytic normals.
//
// The mouth opening. Where the mask has both characteristic points `mouth_corner_l` and
// `mouth_corner_r`, the skin is cut along the mouth line between them so that the lips can
// part: the row of quads just below the grid row nearest the corners (the mouth line, a knot
// line of the grid), from the right corner's column to the left corner's, is taken out of
// `mesh.triangles` and kept in `mouthTriangles` (same vertices, counter-clockwise from the
// front). So every consumer of the skin (the spring network, normals, bulges, picking) sees an
// opening, no spring crosses it, and the vertex count and order stay those of the grid. The
// mouth line's vertices are the upper lip's edge, the row below them the lower lip's; at each
// corner the two rows stay joined by the grid's vertical edge. The strip is one grid row high
// (about 1.2 mm on the default face), drawn by the renderer as the mouth's interior: a dark
// line at rest, the open mouth when the lips part. No slit for a mask without both corners,
// with `mouthOpening` off, or when the corners fall on fewer than two quads of one row.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "mimic/geometry/mesh.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/util/expected.h"

namespace mimic {

struct TessellationOptions {
  int samplesPerPatch = 3;
  int wrinkleRefinement = 2;
  double refinementRadius = 0.5;
  bool mouthOpening = true;  // cut the mouth line between the corners (see above)

  Status validate() const;
};

struct WrinkleVertices {
  std::string id;
  std::vector<uint32_t> vertices;  // ordered along the isoline, from its `from` knot to `to`
};

struct PointVertex {
  std::string id;
  uint32_t vertex = 0;  // the mesh vertex nearest the characteristic point in (u, v)
};

// The mouth opening on the grid: the quads between rows `row` - 1 and `row`, columns
// `firstColumn` to `lastColumn` (the right and the left corner's columns).
struct MouthSlit {
  int row = 0;          // the mouth line: the upper lip's edge; the lower lip's is row - 1
  int firstColumn = 0;  // the right corner (smaller u)
  int lastColumn = 0;   // the left corner
};

struct MaskMesh {
  TriMesh mesh;
  int columns = 0;
  int rows = 0;
  std::vector<double> uSamples;  // size columns
  std::vector<double> vSamples;  // size rows
  std::vector<WrinkleVertices> wrinkles;
  std::vector<PointVertex> points;
  std::optional<MouthSlit> mouth;
  // The mouth's interior: the strip cut out of the skin (empty without a slit).
  std::vector<std::array<uint32_t, 3>> mouthTriangles;

  uint32_t vertex(int c, int r) const { return uint32_t(c + columns * r); }
  const WrinkleVertices* findWrinkle(const std::string& id) const;
};

// Sample positions over [0, patches] for the given refined knot lines (see the contract above).
std::vector<double> gradedSamples(int patches, const std::vector<int>& refinedKnots,
                                  const TessellationOptions& options);

// The skin's triangles followed by the mouth's interior (mm.mesh.triangles, then
// mm.mouthTriangles): what a mesh file carries, a closed surface whose strip is the mouth line
// at rest and the opening's inside where the lips part (a file has one material).
std::vector<std::array<uint32_t, 3>> skinAndMouthTriangles(const MaskMesh& mm);

Expected<MaskMesh> tessellateMask(const WrinkleMask& mask, const TessellationOptions& options = {});

}  // namespace mimic
