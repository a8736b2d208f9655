#include "mimic/mask/mask_tessellation.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace mimic {

Status TessellationOptions::validate() const {
  if (samplesPerPatch < 1 || samplesPerPatch > 64)
    return Error{"samples per patch must be in [1, 64], not " + std::to_string(samplesPerPatch)};
  if (wrinkleRefinement < 1 || wrinkleRefinement > 16)
    return Error{"wrinkle refinement must be in [1, 16], not " + std::to_string(wrinkleRefinement)};
  if (!std::isfinite(refinementRadius) || refinementRadius < 0.0 || refinementRadius > 4.0)
    return Error{"refinement radius must be in [0, 4] patches"};
  return {};
}

const WrinkleVertices* MaskMesh::findWrinkle(const std::string& id) const {
  for (const WrinkleVertices& w : wrinkles)
    if (w.id == id) return &w;
  return nullptr;
}

namespace {

// Sample density (samples per unit parameter) at x.
double density(double x, const std::vector<int>& knots, const TessellationOptions& o) {
  const double base = o.samplesPerPatch;
  const double fine = base * o.wrinkleRefinement;
  double best = base;
  for (int k : knots) {
    const double d = std::abs(x - k);
    const double r = o.refinementRadius;
    double rho = base;
    if (d <= r)
      rho = fine;
    else if (d < 2 * r)
      rho = fine + (base - fine) * (d - r) / r;
    best = std::max(best, rho);
  }
  return best;
}

// Index of the sample equal to knot k (knots are sampled exactly).
std::vector<int> knotIndices(const std::vector<double>& samples, int patches) {
  std::vector<int> idx(size_t(patches) + 1, 0);
  for (size_t s = 0; s < samples.size(); ++s) {
    const double r = std::round(samples[s]);
    if (std::abs(samples[s] - r) < 1e-12) idx[size_t(r)] = int(s);
  }
  return idx;
}

int nearestSample(const std::vector<double>& samples, double x) {
  auto it = std::lower_bound(samples.begin(), samples.end(), x);
  if (it == samples.end()) return int(samples.size()) - 1;
  if (it == samples.begin()) return 0;
  return (*it - x) < (x - *(it - 1)) ? int(it - samples.begin()) : int(it - samples.begin()) - 1;
}

void buildTriangles(MaskMesh& mm) {
  const double uMid = mm.uSamples.back() * 0.5;
  auto& tris = mm.mesh.triangles;
  tris.reserve(size_t(mm.columns - 1) * size_t(mm.rows - 1) * 2);
  for (int r = 0; r + 1 < mm.rows; ++r) {
    for (int c = 0; c + 1 < mm.columns; ++c) {
      const uint32_t a = mm.vertex(c, r), b = mm.vertex(c + 1, r);
      const uint32_t d = mm.vertex(c, r + 1), e = mm.vertex(c + 1, r + 1);
      // Diagonals mirror about the middle column so that the mesh is left-right symmetric.
      const bool leftHalf = 0.5 * (mm.uSamples[size_t(c)] + mm.uSamples[size_t(c) + 1]) < uMid;
      if (leftHalf) {
        tris.push_back({a, b, e});
        tris.push_back({a, e, d});
      } else {
        tris.push_back({a, b, d});
        tris.push_back({b, e, d});
      }
    }
  }
}

const CharacteristicPoint* findPoint(const WrinkleMask& mask, const std::string& id) {
  for (const CharacteristicPoint& p : mask.points)
    if (p.id == id) return &p;
  return nullptr;
}

// Cuts the mouth line between the corners: the quads of the row below it leave the skin for
// mm.mouthTriangles. buildTriangles() wrote quad (c, r) as triangles 2 (c + (columns - 1) r)
// and the next, so the strip is found by index and the skin's order is kept.
void cutMouth(MaskMesh& mm, const WrinkleMask& mask) {
  const CharacteristicPoint* left = findPoint(mask, "mouth_corner_l");
  const CharacteristicPoint* right = findPoint(mask, "mouth_corner_r");
  if (!left || !right) return;
  const int row = nearestSample(mm.vSamples, 0.5 * (left->uv.y + right->uv.y));
  const int first = nearestSample(mm.uSamples, std::min(left->uv.x, right->uv.x));
  const int last = nearestSample(mm.uSamples, std::max(left->uv.x, right->uv.x));
  // Two quads at least, so that the opening has an inside between its two corner edges.
  if (row < 1 || last - first < 2) return;
  mm.mouth = MouthSlit{row, first, last};
  const size_t quadsPerRow = size_t(mm.columns - 1);
  const size_t begin = 2 * (size_t(row - 1) * quadsPerRow + size_t(first));
  const size_t end = 2 * (size_t(row - 1) * quadsPerRow + size_t(last));
  auto& tris = mm.mesh.triangles;
  mm.mouthTriangles.assign(tris.begin() + long(begin), tris.begin() + long(end));
  tris.erase(tris.begin() + long(begin), tris.begin() + long(end));
}

}  // namespace

std::vector<double> gradedSamples(int patches, const std::vector<int>& refinedKnots,
                                  const TessellationOptions& o) {
  // Per patch: integrate the density, round to a sample count, and place samples at equal
  // steps of the cumulative density. Symmetric densities give symmetric samples.
  constexpr int kQuad = 64;
  std::vector<double> out{0.0};
  for (int p = 0; p < patches; ++p) {
    std::vector<double> cdf(kQuad + 1, 0.0);
    for (int q = 0; q < kQuad; ++q) {
      const double x = p + (q + 0.5) / kQuad;
      cdf[size_t(q) + 1] = cdf[size_t(q)] + density(x, refinedKnots, o) / kQuad;
    }
    const int m = std::max(1, int(std::lround(cdf[kQuad])));
    for (int s = 1; s < m; ++s) {
      const double target = cdf[kQuad] * s / m;
      const auto it = std::lower_bound(cdf.begin(), cdf.end(), target);
      const int q = std::max(1, int(it - cdf.begin()));
      const double t = (target - cdf[size_t(q) - 1]) / (cdf[size_t(q)] - cdf[size_t(q) - 1]);
      out.push_back(p + (q - 1 + t) / kQuad);
    }
    out.push_back(p + 1.0);
  }
  return out;
}

std::vector<std::array<uint32_t, 3>> skinAndMouthTriangles(const MaskMesh& mm) {
  std::vector<std::array<uint32_t, 3>> all = mm.mesh.triangles;
  all.insert(all.end(), mm.mouthTriangles.begin(), mm.mouthTriangles.end());
  return all;
}

Expected<MaskMesh> tessellateMask(const WrinkleMask& mask, const TessellationOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  if (Status st = validateMask(mask); !st) return st.error();
  const int pu = mask.grid.patchesU(), pv = mask.grid.patchesV();
  std::set<int> refineU, refineV;
  for (const Wrinkle& w : mask.wrinkles) {
    if (w.axis == IsoAxis::U)
      refineU.insert(w.line);
    else
      refineV.insert(w.line);
  }
  // Refinement in u is made symmetric so that mirrored wrinkles refine alike even when a mask
  // is edited on one side only.
  for (int k : std::vector<int>(refineU.begin(), refineU.end())) refineU.insert(pu - k);
  MaskMesh mm;
  mm.uSamples = gradedSamples(pu, {refineU.begin(), refineU.end()}, options);
  mm.vSamples = gradedSamples(pv, {refineV.begin(), refineV.end()}, options);
  mm.columns = int(mm.uSamples.size());
  mm.rows = int(mm.vSamples.size());

  const CardinalSurface surface = mask.surface();
  const size_t n = size_t(mm.columns) * size_t(mm.rows);
  mm.mesh.positions.resize(n);
  mm.mesh.normals.resize(n);
  mm.mesh.uvs.resize(n);
  for (int r = 0; r < mm.rows; ++r) {
    for (int c = 0; c < mm.columns; ++c) {
      const double u = mm.uSamples[size_t(c)], v = mm.vSamples[size_t(r)];
      const SurfacePoint sp = surface.evaluate(u, v);
      const uint32_t k = mm.vertex(c, r);
      mm.mesh.positions[k] = glm::vec3(sp.position);
      mm.mesh.normals[k] = glm::vec3(sp.normal);
      mm.mesh.uvs[k] = glm::vec2(float(u), float(v));
    }
  }
  buildTriangles(mm);
  if (options.mouthOpening) cutMouth(mm, mask);

  const std::vector<int> uKnot = knotIndices(mm.uSamples, pu);
  const std::vector<int> vKnot = knotIndices(mm.vSamples, pv);
  for (const Wrinkle& w : mask.wrinkles) {
    WrinkleVertices wv{w.id, {}};
    if (w.axis == IsoAxis::U) {
      for (int r = vKnot[size_t(w.from)]; r <= vKnot[size_t(w.to)]; ++r)
        wv.vertices.push_back(mm.vertex(uKnot[size_t(w.line)], r));
    } else {
      for (int c = uKnot[size_t(w.from)]; c <= uKnot[size_t(w.to)]; ++c)
        wv.vertices.push_back(mm.vertex(c, vKnot[size_t(w.line)]));
    }
    mm.wrinkles.push_back(std::move(wv));
  }
  for (const CharacteristicPoint& p : mask.points)
    mm.points.push_back(
        {p.id, mm.vertex(nearestSample(mm.uSamples, p.uv.x), nearestSample(mm.vSamples, p.uv.y))});
  return mm;
}

}  // namespace mimic
