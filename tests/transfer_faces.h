#pragma once
// New faces for the mask-transfer tests and benchmark, made in code: the reference mask's
// surface, re-proportioned, rotated, moved and (for irregularFace) swollen and re-meshed at
// another density with jittered samples and random diagonals. Their characteristic points are
// known exactly (the same map applied to the reference mask's points), so the landmarks are
// exact and a transfer can be checked against the transformed reference.
//
// Header-only so that tests/transfer_*_test.cpp and tools/bench/transfer_bench.cpp share one
// generator.

#include <cmath>
#include <cstdint>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat3x3.hpp>

#include "mimic/geometry/mesh.h"
#include "mimic/mask/mask_io.h"
#include "mimic/mask/mask_tessellation.h"
#include "mimic/transfer/landmarks.h"
#include "mimic/transfer/mask_transfer.h"

namespace mimic::testing_faces {

struct FaceTransform {
  glm::dmat3 linear{1.0};
  glm::dvec3 offset{0.0};
  glm::dvec3 apply(const glm::dvec3& p) const { return linear * p + offset; }
};

// 0.9 x narrower, 1.1 x taller, rotated 20 degrees about (1, 2, 0.5), moved.
inline FaceTransform stretchedRotatedMoved() {
  const glm::dmat4 rot =
      glm::rotate(glm::dmat4(1.0), glm::radians(20.0), glm::normalize(glm::dvec3(1, 2, 0.5)));
  const glm::dmat3 scale(glm::dvec3(0.9, 0, 0), glm::dvec3(0, 1.1, 0), glm::dvec3(0, 0, 1));
  return {glm::dmat3(rot) * scale, glm::dvec3(30.0, -12.0, 55.0)};
}

// 1.15 x wider, 0.95 x as tall, 1.2 x deeper, turned 35 degrees about (-0.3, 1, 0.2) and 10
// degrees nose-down: a broad face looking away from +Z, far from the origin.
inline FaceTransform broadTurned() {
  glm::dmat4 rot =
      glm::rotate(glm::dmat4(1.0), glm::radians(35.0), glm::normalize(glm::dvec3(-0.3, 1, 0.2)));
  rot = rot * glm::rotate(glm::dmat4(1.0), glm::radians(10.0), glm::dvec3(1, 0, 0));
  const glm::dmat3 scale(glm::dvec3(1.15, 0, 0), glm::dvec3(0, 0.95, 0), glm::dvec3(0, 0, 1.2));
  return {glm::dmat3(rot) * scale, glm::dvec3(-140.0, 260.0, -75.0)};
}

// The reference mask tessellated at `samplesPerPatch`, transformed.
inline TriMesh tessellatedFace(const FaceTransform& t, int samplesPerPatch) {
  TessellationOptions o;
  o.samplesPerPatch = samplesPerPatch;
  Expected<MaskMesh> m = tessellateMask(referenceMask(), o);
  if (!m) return {};
  TriMesh face = m->mesh;
  face.triangles = skinAndMouthTriangles(*m);  // a scanned face has no mouth opening
  for (glm::vec3& p : face.positions) p = glm::vec3(t.apply(glm::dvec3(p)));
  face.normals.clear();
  face.uvs.clear();
  return face;
}

// Landmarks at the transformed reference characteristic points, all of them.
inline Landmarks transformedLandmarks(const FaceTransform& t) {
  Landmarks lm;
  lm.source = "landmarks.json";
  const WrinkleMask& mask = referenceMask();
  for (const std::string& id : requiredPointIds()) {
    lm.ids.push_back(id);
    lm.positions.push_back(t.apply(pointPosition(mask, *mask.findPoint(id))));
  }
  return lm;
}

struct IrregularFaceOptions {
  int columns = 130, rows = 100;  // samples over the mask's (u, v) domain: ~13,000 vertices
  double jitter = 0.35;           // of a sample cell, interior samples only
  uint32_t seed = 1;
  double cheekSwell = 5.0;  // mm along the normal, Gaussian bumps on both cheeks
};

// Small deterministic generator (the standard distributions differ between library versions).
struct SplitMix {
  uint64_t state;
  double uniform() {  // [0, 1)
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
};

// The reference surface at (u, v), swollen along its normal on the cheeks, before transforming.
inline glm::dvec3 swollenPoint(const WrinkleMask& mask, const IrregularFaceOptions& o, double u,
                               double v) {
  const SurfacePoint sp = mask.surface().evaluate(u, v);
  const double cu = 0.5 * mask.surface().uMax(), du = 0.27 * mask.surface().uMax();
  const double cv = 0.3 * mask.surface().vMax(), sigma = 0.12 * mask.surface().uMax();
  auto bump = [&](double u0) {
    const double a = (u - u0) / sigma, b = (v - cv) / sigma;
    return std::exp(-0.5 * (a * a + b * b));
  };
  return sp.position + o.cheekSwell * (bump(cu - du) + bump(cu + du)) * sp.normal;
}

// A face that is not the reference mask's tessellation: another density, jittered samples,
// random quad diagonals, swollen cheeks, then transformed. uvs hold the (u, v) sampled.
inline TriMesh irregularFace(const FaceTransform& t, const IrregularFaceOptions& o = {}) {
  const WrinkleMask& mask = referenceMask();
  const double uMax = mask.surface().uMax(), vMax = mask.surface().vMax();
  SplitMix rng{o.seed};
  TriMesh face;
  const double cu = uMax / (o.columns - 1), cv = vMax / (o.rows - 1);
  for (int r = 0; r < o.rows; ++r)
    for (int c = 0; c < o.columns; ++c) {
      double u = c * cu, v = r * cv;
      if (c > 0 && c + 1 < o.columns) u += (2.0 * rng.uniform() - 1.0) * o.jitter * cu;
      if (r > 0 && r + 1 < o.rows) v += (2.0 * rng.uniform() - 1.0) * o.jitter * cv;
      face.positions.emplace_back(t.apply(swollenPoint(mask, o, u, v)));
      face.uvs.emplace_back(float(u), float(v));
    }
  auto id = [&](int c, int r) { return uint32_t(c + o.columns * r); };
  for (int r = 0; r + 1 < o.rows; ++r)
    for (int c = 0; c + 1 < o.columns; ++c) {
      const uint32_t a = id(c, r), b = id(c + 1, r), d = id(c + 1, r + 1), e = id(c, r + 1);
      // Counter-clockwise seen from +Z before transforming (u to +X, v to +Y).
      if (rng.uniform() < 0.5) {
        face.triangles.push_back({a, b, d});
        face.triangles.push_back({a, d, e});
      } else {
        face.triangles.push_back({a, b, e});
        face.triangles.push_back({b, d, e});
      }
    }
  return face;
}

// Landmarks of irregularFace: the same swollen, transformed surface at the points' (u, v).
inline Landmarks irregularFaceLandmarks(const FaceTransform& t,
                                        const IrregularFaceOptions& o = {}) {
  Landmarks lm;
  lm.source = "landmarks.json";
  const WrinkleMask& mask = referenceMask();
  for (const std::string& id : requiredPointIds()) {
    const glm::dvec2 uv = mask.findPoint(id)->uv;
    lm.ids.push_back(id);
    lm.positions.push_back(t.apply(swollenPoint(mask, o, uv.x, uv.y)));
  }
  return lm;
}

// --- Meshes that are not faces, with the reference landmarks moved onto them ---

// A 400 x 400 mm square in the plane z = `z`, facing +Z, `n` x `n` quads.
inline TriMesh planeMesh(double z, int n = 40) {
  TriMesh m;
  for (int r = 0; r <= n; ++r)
    for (int c = 0; c <= n; ++c)
      m.positions.emplace_back(-200.0 + 400.0 * c / n, -200.0 + 400.0 * r / n, z);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const uint32_t a = uint32_t(c + (n + 1) * r), b = a + 1, d = a + uint32_t(n + 1) + 1,
                     e = a + uint32_t(n + 1);
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, e});
    }
  return m;
}

// A UV sphere (`rings` x 2 `rings` quads), outward facing.
inline TriMesh sphereMesh(const glm::dvec3& centre, double radius, int rings = 48) {
  TriMesh m;
  const double pi = 3.14159265358979323846;
  const int seg = 2 * rings;
  m.positions.emplace_back(centre + glm::dvec3(0, -radius, 0));
  for (int r = 1; r < rings; ++r)
    for (int c = 0; c < seg; ++c) {
      const double th = pi * r / rings - 0.5 * pi, ph = 2.0 * pi * c / seg;
      m.positions.emplace_back(centre + radius * glm::dvec3(std::cos(th) * std::sin(ph),
                                                            std::sin(th),
                                                            std::cos(th) * std::cos(ph)));
    }
  m.positions.emplace_back(centre + glm::dvec3(0, radius, 0));
  auto id = [&](int r, int c) { return uint32_t(1 + (r - 1) * seg + (c % seg)); };
  const uint32_t top = uint32_t(m.positions.size() - 1);
  for (int c = 0; c < seg; ++c) {
    m.triangles.push_back({0, id(1, c + 1), id(1, c)});
    m.triangles.push_back({top, id(rings - 1, c), id(rings - 1, c + 1)});
  }
  for (int r = 1; r + 1 < rings; ++r)
    for (int c = 0; c < seg; ++c) {
      m.triangles.push_back({id(r, c), id(r, c + 1), id(r + 1, c + 1)});
      m.triangles.push_back({id(r, c), id(r + 1, c + 1), id(r + 1, c)});
    }
  return m;
}

// The reference landmarks pressed onto the plane z = `z`.
inline Landmarks landmarksOnPlane(double z) {
  Landmarks lm = transformedLandmarks({});
  for (glm::dvec3& p : lm.positions) p.z = z;
  return lm;
}

// The reference landmarks moved radially onto a sphere.
inline Landmarks landmarksOnSphere(const glm::dvec3& centre, double radius) {
  Landmarks lm = transformedLandmarks({});
  for (glm::dvec3& p : lm.positions) p = centre + radius * glm::normalize(p - centre);
  return lm;
}

// The reference mask transferred onto the broad, turned, re-meshed face: the "transferred face"
// the skin tests and the fold and release benchmarks measure beside the default one.
inline Expected<WrinkleMask> broadTurnedMask() {
  const FaceTransform t = broadTurned();
  Expected<TransferResult> r =
      transferMask(referenceMask(), irregularFace(t), irregularFaceLandmarks(t));
  if (!r) return r.error();
  return std::move(r->mask);
}

}  // namespace mimic::testing_faces
