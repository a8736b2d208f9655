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

struct MaskMesh {
  TriMesh mesh;
  int columns = 0;
  int rows = 0;
  std::vector<double> uSamples;  // size columns
  std::vector<double> vSamples;  // size rows
  std::vector<WrinkleVertices> wrinkles;
  std::vector<PointVertex> points;

  uint32_t vertex(int c, int r) const { return uint32_t(c + columns * r); }
  const WrinkleVertices* findWrinkle(const std::string& id) const;
};

// Sample positions over [0, patches] for the given refined knot lines (see the contract above).
std::vector<double> gradedSamples(int patches, const std::vector<int>& refinedKnots,
                                  const TessellationOptions& options);

Expected<MaskMesh> tessellateMask(const WrinkleMask& mask, const TessellationOptions& options = {});

}  // namespace mimic
