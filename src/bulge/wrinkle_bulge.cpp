#include "mimic/bulge/wrinkle_bulge.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

#include <glm/geometric.hpp>

namespace mimic {
namespace {

constexpr int kMaxArcSamples = 64;
constexpr double kHalfPi = std::numbers::pi / 2;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

bool finite(const glm::dvec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// A Hermite segment in its chord frame (P0 at the origin, P1 at (d, 0)), evaluated directly:
// the tangents are computed once, not per point as bulgePoint does.
struct Curve {
  double d;
  glm::dvec2 t0, t1;

  explicit Curve(const BulgeSegment& s)
      : d(s.d), t0(bulgeStartTangent(s)), t1(bulgeEndTangent(s)) {}
  glm::dvec2 at(double u) const {
    const double u2 = u * u, u3 = u2 * u;
    const double h01 = 3.0 * u2 - 2.0 * u3, h10 = u3 - 2.0 * u2 + u, h11 = u3 - u2;
    return {h01 * d + h10 * t0.x + h11 * t1.x, h10 * t0.y + h11 * t1.y};
  }
};

// Points of `c` at the given arc-length fractions (increasing, in [0, 1]), from a polyline of
// `samples` uniform parameter steps: the in-between vertices keep their rest spacing along the
// section.
void pointsAtFractions(const Curve& c, int samples, const double* fractions, int count,
                       glm::dvec2* out) {
  std::array<glm::dvec2, kMaxArcSamples + 1> pts;
  std::array<double, kMaxArcSamples + 1> cum;
  pts[0] = {0.0, 0.0};
  cum[0] = 0.0;
  for (int j = 1; j <= samples; ++j) {
    pts[size_t(j)] = c.at(double(j) / samples);
    cum[size_t(j)] = cum[size_t(j) - 1] + glm::length(pts[size_t(j)] - pts[size_t(j) - 1]);
  }
  const double total = cum[size_t(samples)];
  int j = 1;
  for (int i = 0; i < count; ++i) {
    const double target = fractions[i] * total;
    while (j < samples && cum[size_t(j)] < target) ++j;
    const double span = cum[size_t(j)] - cum[size_t(j) - 1];
    const double t = span > 0.0 ? std::clamp((target - cum[size_t(j) - 1]) / span, 0.0, 1.0) : 0.0;
    out[i] = pts[size_t(j) - 1] + t * (pts[size_t(j)] - pts[size_t(j) - 1]);
  }
}

double polylineLength(const std::vector<glm::vec3>& positions, const uint32_t* vertices,
                      size_t count) {
  double length = 0.0;
  for (size_t i = 1; i < count; ++i)
    length +=
        glm::length(glm::dvec3(positions[vertices[i]]) - glm::dvec3(positions[vertices[i - 1]]));
  return length;
}

// Outward normal of the grid at vertex v from its neighbours along the two grid directions
// (central differences, one-sided at the border); zero when degenerate.
glm::dvec3 gridNormal(const std::vector<glm::vec3>& p, int columns, int rows, uint32_t v,
                      double sign) {
  const int c = int(v % uint32_t(columns)), r = int(v / uint32_t(columns));
  const auto at = [&](int cc, int rr) { return glm::dvec3(p[size_t(cc + columns * rr)]); };
  const glm::dvec3 du = at(std::min(c + 1, columns - 1), r) - at(std::max(c - 1, 0), r);
  const glm::dvec3 dv = at(c, std::min(r + 1, rows - 1)) - at(c, std::max(r - 1, 0));
  const glm::dvec3 n = sign * glm::cross(du, dv);
  const double len = glm::length(n);
  if (!(len > 1e-12) || !std::isfinite(len)) return glm::dvec3(0.0);
  return n / len;
}

}  // namespace

Status WrinkleBulgeOptions::validate() const {
  std::string error;
  if (!symmetricTable.validate(&error)) return Error{"symmetric table: " + error};
  if (!asymmetricTable.validate(&error)) return Error{"asymmetric table: " + error};
  if (symmetricTable.alphaMax < std::numbers::pi - 1e-12 ||
      asymmetricTable.alphaMax < std::numbers::pi - 1e-12)
    return Error{"the tables must span alpha in [0, pi] (alpha_min + pi/2 on a curved surface)"};
  if (!solver.validate(&error)) return Error{"solver: " + error};
  if (!std::isfinite(solveChord) || solveChord <= 0.0)
    return Error{"solveChord must be finite and > 0, not " + fmt(solveChord)};
  if (!std::isfinite(sectionSpacing) || sectionSpacing < 0.0)
    return Error{"sectionSpacing must be finite and >= 0, not " + fmt(sectionSpacing)};
  if (!std::isfinite(widthScale) || widthScale <= 0.0 || widthScale > 10.0)
    return Error{"widthScale must be in (0, 10], not " + fmt(widthScale)};
  if (!std::isfinite(taperFraction) || taperFraction <= 0.0 || taperFraction > 0.5)
    return Error{"taperFraction must be in (0, 0.5], not " + fmt(taperFraction)};
  if (!std::isfinite(lengthTolerance) || lengthTolerance <= 0.0 || lengthTolerance >= 0.1)
    return Error{"lengthTolerance must be in (0, 0.1), not " + fmt(lengthTolerance)};
  if (maxCorrections < 0 || maxCorrections > 20)
    return Error{"maxCorrections must be in [0, 20], not " + std::to_string(maxCorrections)};
  if (!std::isfinite(maxLengthRatio) || maxLengthRatio <= 1.0 || maxLengthRatio > 10.0)
    return Error{"maxLengthRatio must be in (1, 10], not " + fmt(maxLengthRatio)};
  if (!std::isfinite(maxSideRatio) || maxSideRatio < 1.0)
    return Error{"maxSideRatio must be finite and >= 1, not " + fmt(maxSideRatio)};
  if (arcSamples < 4 || arcSamples > kMaxArcSamples)
    return Error{"arcSamples must be in [4, " + std::to_string(kMaxArcSamples) + "], not " +
                 std::to_string(arcSamples)};
  return {};
}

namespace {

// Grid steps from `center` along one direction (dc, dr) whose rest polyline length is closest
// to `target`; 0 when the border is right there.
int stepsForLength(const MaskMesh& m, int c, int r, int dc, int dr, double target) {
  const std::vector<glm::vec3>& p = m.mesh.positions;
  double length = 0.0;
  int best = 0;
  double bestError = target;
  for (int j = 1;; ++j) {
    const int cc = c + j * dc, rr = r + j * dr;
    if (cc < 0 || rr < 0 || cc >= m.columns || rr >= m.rows) break;
    length +=
        glm::length(glm::dvec3(p[m.vertex(cc, rr)]) - glm::dvec3(p[m.vertex(cc - dc, rr - dr)]));
    const double error = std::abs(length - target);
    if (error < bestError) {
      bestError = error;
      best = j;
    }
    if (length >= target) break;
  }
  return best;
}

// The largest number of steps available from (c, r) in direction (dc, dr).
int stepsToBorder(const MaskMesh& m, int c, int r, int dc, int dr) {
  if (dc > 0) return m.columns - 1 - c;
  if (dc < 0) return c;
  if (dr > 0) return m.rows - 1 - r;
  return r;
}

}  // namespace

Expected<WrinkleBulge> WrinkleBulge::create(const MaskMesh& rest, const WrinkleMask& mask,
                                            const WrinkleBulgeOptions& options) {
  if (Status st = options.validate(); !st) return withContext(st.error(), "wrinkle bulge options");
  const size_t n = rest.mesh.positions.size();
  if (rest.columns < 2 || rest.rows < 2 || size_t(rest.columns) * size_t(rest.rows) != n)
    return Error{"wrinkle bulge: the mesh is not a " + std::to_string(rest.columns) + " x " +
                 std::to_string(rest.rows) + " grid (" + std::to_string(n) + " vertices)"};
  if (rest.wrinkles.size() != mask.wrinkles.size())
    return Error{"wrinkle bulge: the mesh has " + std::to_string(rest.wrinkles.size()) +
                 " wrinkles, the mask " + std::to_string(mask.wrinkles.size())};
  for (const glm::vec3& p : rest.mesh.positions)
    if (!finite(glm::dvec3(p))) return Error{"wrinkle bulge: non-finite rest position"};

  WrinkleBulge wb;
  wb.options_ = options;
  wb.columns_ = rest.columns;
  wb.rows_ = rest.rows;
  wb.vertexCount_ = n;

  // The grid's (∂u × ∂v) and the mesh's normals should agree; take whichever sign they share.
  {
    std::vector<glm::vec3> normals = rest.mesh.normals;
    if (normals.size() != n)
      normals = computeVertexNormals(rest.mesh.positions, rest.mesh.triangles);
    double agreement = 0.0;
    for (uint32_t v = 0; v < n; ++v)
      agreement += glm::dot(gridNormal(rest.mesh.positions, rest.columns, rest.rows, v, 1.0),
                            glm::dvec3(normals[v]));
    wb.normalSign_ = agreement < 0.0 ? -1.0f : 1.0f;
  }

  Expected<ArcLengthTable> sym = ArcLengthTable::build(options.symmetricTable);
  if (!sym) return withContext(sym.error(), "wrinkle bulge symmetric table");
  Expected<ArcLengthTable> asym = ArcLengthTable::build(options.asymmetricTable);
  if (!asym) return withContext(asym.error(), "wrinkle bulge asymmetric table");
  wb.symmetric_ = std::make_shared<const ArcLengthTable>(std::move(sym).value());
  wb.asymmetric_ = std::make_shared<const ArcLengthTable>(std::move(asym).value());

  const double uMid = 0.5 * (rest.uSamples.front() + rest.uSamples.back());
  const std::vector<glm::vec3>& p = rest.mesh.positions;
  std::vector<uint32_t> slotOf(n, UINT32_MAX);

  for (size_t k = 0; k < mask.wrinkles.size(); ++k) {
    const Wrinkle& w = mask.wrinkles[k];
    const WrinkleVertices& wv = rest.wrinkles[k];
    if (wv.id != w.id)
      return Error{"wrinkle bulge: mesh wrinkle " + std::to_string(k) + " is '" + wv.id +
                   "', the mask's is '" + w.id + "'"};
    wb.wrinkleIds_.push_back(w.id);
    wb.wrinkleEmphasis_.push_back(w.emphasis);
    if (wv.vertices.size() < 3) continue;  // no interior section: nothing to bulge
    for (uint32_t v : wv.vertices)
      if (v >= n) return Error{"wrinkle bulge: wrinkle '" + w.id + "' has a vertex off the mesh"};

    // The run goes along a row (consecutive indices) or a column; sections go across it.
    const bool alongRow = wv.vertices[1] == wv.vertices[0] + 1;
    if (!alongRow && wv.vertices[1] != wv.vertices[0] + uint32_t(rest.columns))
      return Error{"wrinkle bulge: wrinkle '" + w.id + "' is not a run of grid vertices"};
    const int dc = alongRow ? 0 : 1, dr = alongRow ? 1 : 0;
    const double halfWidth = options.widthScale * w.width / 2;

    // One vertex count per side for the whole wrinkle, so neighbouring rolls match.
    int sideSteps[2] = {0, 0};
    for (int side = 0; side < 2; ++side) {
      const int s = side == 0 ? -1 : 1;
      double total = 0.0;
      for (uint32_t v : wv.vertices)
        total += stepsForLength(rest, int(v % uint32_t(rest.columns)),
                                int(v / uint32_t(rest.columns)), s * dc, s * dr, halfWidth);
      sideSteps[side] = std::max(2, int(std::lround(total / double(wv.vertices.size()))));
      // A grid too coarse for the wrinkle (two steps much longer than width/2) would make a
      // wide spike of one or two vertices, not a roll: that side does not roll.
      double sideLength = 0.0;
      int counted = 0;
      for (uint32_t v : wv.vertices) {
        const int c = int(v % uint32_t(rest.columns)), r = int(v / uint32_t(rest.columns));
        const int steps = std::min(sideSteps[side], stepsToBorder(rest, c, r, s * dc, s * dr));
        if (steps < 2) continue;
        std::vector<uint32_t> line;
        for (int j = 0; j <= steps; ++j)
          line.push_back(rest.vertex(c + s * j * dc, r + s * j * dr));
        sideLength += polylineLength(p, line.data(), line.size());
        ++counted;
      }
      if (counted > 0 && sideLength / counted > options.maxSideRatio * halfWidth)
        sideSteps[side] = 0;
    }

    // Taper weights from the rest arc length along the line.
    std::vector<double> along(wv.vertices.size(), 0.0);
    for (size_t i = 1; i < wv.vertices.size(); ++i)
      along[i] = along[i - 1] +
                 glm::length(glm::dvec3(p[wv.vertices[i]]) - glm::dvec3(p[wv.vertices[i - 1]]));
    const double lineLength = along.back();
    std::vector<std::array<uint32_t, 2>> sectionHalves;

    for (size_t i = 0; i < wv.vertices.size(); ++i) {
      const uint32_t center = wv.vertices[i];
      const int c = int(center % uint32_t(rest.columns)), r = int(center / uint32_t(rest.columns));
      BulgeCrossSection sec;
      sec.wrinkle = uint32_t(k);
      sec.center = center;
      const double t = lineLength > 0.0 ? std::min(along[i], lineLength - along[i]) /
                                              (options.taperFraction * lineLength)
                                        : 0.0;
      sec.taper = smoothstep(t);
      const int below = std::min(sideSteps[0], stepsToBorder(rest, c, r, -dc, -dr));
      const int above = std::min(sideSteps[1], stepsToBorder(rest, c, r, dc, dr));
      for (int j = -below; j <= above; ++j)
        sec.vertices.push_back(rest.vertex(c + j * dc, r + j * dr));
      sec.centerIndex = uint32_t(below);
      sec.restLength = polylineLength(p, sec.vertices.data(), sec.vertices.size());
      sec.restChord =
          glm::length(glm::dvec3(p[sec.vertices.back()]) - glm::dvec3(p[sec.vertices.front()]));
      const bool asymmetric = w.kind == BulgeKind::Asymmetric;
      // The overhanging side of an asymmetric fold: the cheek (away from the midline) for a
      // fold across u, the upper skin for one across v.
      const bool overhangAbove = alongRow ? true : rest.uSamples[size_t(c)] >= uMid;
      sec.rollBelow = below >= 2 && (!asymmetric || !overhangAbove);
      sec.rollAbove = above >= 2 && (!asymmetric || overhangAbove);

      const uint32_t sectionIndex = uint32_t(wb.sections_.size());
      uint32_t halfIndex[2] = {UINT32_MAX, UINT32_MAX};
      for (int side = 0; side < 2; ++side) {
        const int steps = side == 0 ? below : above;
        if (steps < 2) continue;
        Half h;
        h.section = sectionIndex;
        h.begin = uint32_t(wb.halfVertex_.size());
        h.count = uint32_t(steps + 1);
        h.asymmetric = asymmetric;
        h.rolls = side == 0 ? sec.rollBelow : sec.rollAbove;
        for (int j = 0; j <= steps; ++j) {
          const int jj = side == 0 ? -j : j;
          wb.halfVertex_.push_back(rest.vertex(c + jj * dc, r + jj * dr));
        }
        const uint32_t* hv = wb.halfVertex_.data() + h.begin;
        h.restLength = polylineLength(p, hv, h.count);
        double run = 0.0;
        for (uint32_t j = 0; j < h.count; ++j) {
          if (j > 0) run += glm::length(glm::dvec3(p[hv[j]]) - glm::dvec3(p[hv[j - 1]]));
          wb.halfFraction_.push_back(h.restLength > 0.0 ? run / h.restLength
                                                        : double(j) / (h.count - 1));
          uint32_t slot = UINT32_MAX;
          if (j > 0 && j + 1 < h.count && h.rolls) {
            if (slotOf[hv[j]] == UINT32_MAX) {
              slotOf[hv[j]] = uint32_t(wb.slotVertex_.size());
              wb.slotVertex_.push_back(hv[j]);
            }
            slot = slotOf[hv[j]];
          }
          wb.halfSlot_.push_back(slot);
        }
        halfIndex[side] = uint32_t(wb.halves_.size());
        wb.halves_.push_back(h);
      }
      // A one-sided roll takes the dilatation of the whole section.
      if (asymmetric && halfIndex[0] != UINT32_MAX && halfIndex[1] != UINT32_MAX) {
        const int rolling = overhangAbove ? 1 : 0;
        wb.halves_[halfIndex[rolling]].partner = halfIndex[1 - rolling];
      }
      sectionHalves.push_back({halfIndex[0], halfIndex[1]});
      wb.sections_.push_back(std::move(sec));
    }
    wb.assignInterpolation(sectionHalves, along);
  }
  return wb;
}

// Sections are solved at the vertices nearest N + 1 evenly spaced stations along the line
// (N = length / sectionSpacing, so both ends and a mirror-symmetric pattern); those in between
// take their neighbours' profiles, interpolated by arc length.
void WrinkleBulge::assignInterpolation(const std::vector<std::array<uint32_t, 2>>& sectionHalves,
                                       const std::vector<double>& along) {
  const size_t count = sectionHalves.size();
  if (count < 3 || options_.sectionSpacing <= 0.0) return;
  const double total = along.back();
  const int stations = std::max(1, int(std::floor(total / options_.sectionSpacing)));
  std::vector<size_t> solved;
  for (int j = 0; j <= stations; ++j) {
    const double x = total * j / stations;
    const size_t i = size_t(std::lower_bound(along.begin(), along.end(), x) - along.begin());
    size_t best = std::min(i, count - 1);
    if (best > 0 && std::abs(along[best - 1] - x) <= std::abs(along[best] - x)) --best;
    if (solved.empty() || best > solved.back()) solved.push_back(best);
  }
  if (solved.back() != count - 1) solved.push_back(count - 1);
  for (size_t s = 0; s + 1 < solved.size(); ++s) {
    const size_t a = solved[s], b = solved[s + 1];
    for (size_t i = a + 1; i < b; ++i) {
      for (int side = 0; side < 2; ++side) {
        const uint32_t h = sectionHalves[i][size_t(side)];
        const uint32_t ha = sectionHalves[a][size_t(side)], hb = sectionHalves[b][size_t(side)];
        if (h == UINT32_MAX || ha == UINT32_MAX || hb == UINT32_MAX) continue;
        if (halves_[ha].count != halves_[h].count || halves_[hb].count != halves_[h].count ||
            halves_[ha].rolls != halves_[h].rolls || halves_[hb].rolls != halves_[h].rolls)
          continue;  // solved on its own
        halves_[h].from = ha;
        halves_[h].to = hb;
        halves_[h].t = (along[i] - along[a]) / (along[b] - along[a]);
      }
    }
  }
}

struct WrinkleBulge::Frame {
  glm::dvec3 w0, w1;  // W and the far end P
  glm::dvec3 ex, ey;  // along the chord, and the normal in the section's plane
  glm::dvec3 n0, n1;  // surface normals at W and P
  double d = 0.0;
  double alphaMin = 0.0;  // set by alphaMin() where the side is solved
};

// The half-section's plane, spanned by its chord and the surface normal; false
// for degenerate geometry (coincident ends, no normal, a normal along the chord).
bool WrinkleBulge::frame(const std::vector<glm::vec3>& positions, const Half& h, Frame& f) const {
  const uint32_t* hv = halfVertex_.data() + h.begin;
  f.w0 = glm::dvec3(positions[hv[0]]);
  f.w1 = glm::dvec3(positions[hv[h.count - 1]]);
  const glm::dvec3 chord = f.w1 - f.w0;
  f.d = glm::length(chord);
  if (!(f.d > 1e-6) || !std::isfinite(f.d)) return false;
  const glm::dvec3 n0 = gridNormal(positions, columns_, rows_, hv[0], normalSign_);
  const glm::dvec3 n1 = gridNormal(positions, columns_, rows_, hv[h.count - 1], normalSign_);
  if (n0 == glm::dvec3(0.0) || n1 == glm::dvec3(0.0)) return false;
  f.ex = chord / f.d;
  glm::dvec3 ey = n0 + n1;
  ey -= glm::dot(ey, f.ex) * f.ex;
  const double eyLength = glm::length(ey);
  if (!(eyLength > 1e-3)) return false;
  f.ey = ey / eyLength;
  f.n0 = n0;
  f.n1 = n1;
  return true;
}

// Angles of the tangent planes at both ends to the chord: > 0 where the skin is convex,
// < 0 where it is concave (kept above −π/4 so that [|α_min|, α_min + π/2] is not empty).
// Only solved sides need it.
double WrinkleBulge::alphaMin(const Frame& f) {
  const double alpha0 = std::atan2(-glm::dot(f.n0, f.ex), glm::dot(f.n0, f.ey));
  const double alpha1 = std::atan2(glm::dot(f.n1, f.ex), glm::dot(f.n1, f.ey));
  const double a = std::clamp(0.5 * (alpha0 + alpha1), -kHalfPi / 2, kHalfPi);
  return std::isfinite(a) ? a : 0.0;
}

BulgeSummary WrinkleBulge::apply(std::vector<glm::vec3>& positions,
                                 const BulgeParams& params) const {
  BulgeSummary summary;
  summary.wrinkleDepth.assign(wrinkleIds_.size(), 0.0);
  const auto refuse = [&](std::string message) {
    summary.ok = false;
    summary.message = "wrinkle bulge: " + std::move(message);
    return summary;
  };
  if (positions.size() != vertexCount_)
    return refuse("positions have " + std::to_string(positions.size()) + " vertices, the mesh " +
                  std::to_string(vertexCount_));
  std::string error;
  if (!params.skin.validate(&error)) return refuse("skin: " + error);
  if (!std::isfinite(params.age) || params.age < 0.0)
    return refuse("age must be finite and >= 0, not " + fmt(params.age));
  if (!params.emphasis.empty() && params.emphasis.size() != wrinkleIds_.size())
    return refuse("emphasis has " + std::to_string(params.emphasis.size()) + " values for " +
                  std::to_string(wrinkleIds_.size()) + " wrinkles");
  std::vector<double> factor(wrinkleIds_.size());
  for (size_t k = 0; k < factor.size(); ++k) {
    const double e = params.emphasis.empty() ? wrinkleEmphasis_[k] : params.emphasis[k];
    if (!std::isfinite(e) || e < 0.0)
      return refuse("emphasis of '" + wrinkleIds_[k] + "' must be finite and >= 0, not " + fmt(e));
    factor[k] = dilatationFactor(params.skin, params.age, e);
  }
  const WrinkleBulgeOptions& o = options_;

  // What each rolling side must add to its current length: its share of d_real − L, tapered.
  std::vector<double> length(halves_.size()), excess(halves_.size(), 0.0);
  for (size_t h = 0; h < halves_.size(); ++h)
    length[h] = polylineLength(positions, halfVertex_.data() + halves_[h].begin, halves_[h].count);
  for (size_t hi = 0; hi < halves_.size(); ++hi) {
    const Half& h = halves_[hi];
    if (!h.rolls) continue;
    const BulgeCrossSection& sec = sections_[h.section];
    const double f = factor[sec.wrinkle];
    double e = h.partner == UINT32_MAX ? f * h.restLength - length[hi]
                                       : f * (h.restLength + halves_[h.partner].restLength) -
                                             (length[hi] + length[h.partner]);
    e = std::min(sec.taper * e, (o.maxLengthRatio - 1.0) * length[hi]);
    excess[hi] = e > 0.0 ? e : 0.0;  // also 0 for NaN from degenerate positions
  }

  std::vector<glm::dvec3> sum(slotVertex_.size(), glm::dvec3(0.0));
  std::vector<double> weight(slotVertex_.size(), 0.0);
  std::vector<glm::dvec2> offset(halfVertex_.size(), glm::dvec2(0.0));  // C − B, per half vertex
  std::vector<char> sectionBulged(sections_.size(), 0);
  std::vector<glm::dvec3> delta;
  std::vector<glm::dvec2> basePoints;

  // The paper's segment for one side: C − B at each in-between vertex's rest arc fraction.
  // The segment of arc length `target` over the side's chord, α in [lo, f.alphaMin + π/2],
  // read at the chord length solveChord (S is homogeneous).
  const auto solveSegment = [&](const Half& h, const Frame& f, double target, double lo,
                                BulgeSegment& out) {
    const double k = o.solveChord / f.d;
    BulgeQuery q;
    q.d = o.solveChord;
    q.dReal = target * k;
    q.a = o.solveChord;
    q.alphaMin = lo;
    q.alphaMax = f.alphaMin + kHalfPi;
    const BulgeSolution sol = solveBulge(h.asymmetric ? *asymmetric_ : *symmetric_, q, o.solver);
    ++summary.solves;
    if (!sol.ok()) return false;
    if (sol.status == BulgeStatus::kClamped) ++summary.clamped;
    out = {f.d, sol.a / k, sol.alpha, out.asymmetry};
    return true;
  };

  // The paper's segment for one side: C − B at each in-between vertex's rest arc fraction, C
  // the solved segment, B the skin as it is. B is first the segment leaving the chord at
  // α_min with a = d (concave skin: the mirror image, y → −y, of the one at |α_min|, of the
  // same length, and C then leaves above |α_min|); where the skin is too far from that model
  // for C − B to lengthen it (`measuredBase`), B is the segment solved for the side's current
  // length instead, at one more solve.
  const auto solveOffsets = [&](const Half& h, Frame& f, double add, bool measuredBase,
                                glm::dvec2* out) {
    f.alphaMin = alphaMin(f);
    const BulgeAsymmetry asymmetry =
        h.asymmetric ? o.asymmetricTable.asymmetry : o.symmetricTable.asymmetry;
    BulgeSegment base{f.d, f.d, std::abs(f.alphaMin), asymmetry};
    BulgeSegment bulged = base;
    double mirror = f.alphaMin < 0.0 ? -1.0 : 1.0;
    if (measuredBase) {
      mirror = 1.0;
      const double lo = std::max(f.alphaMin, 0.0);
      if (!solveSegment(h, f, length[size_t(&h - halves_.data())], lo, base)) return false;
      if (!solveSegment(h, f, length[size_t(&h - halves_.data())] + add, lo, bulged)) return false;
    } else if (!solveSegment(h, f, bulgeArcLengthGauss16(base) + add, std::abs(f.alphaMin),
                             bulged)) {
      return false;
    }
    const int interior = int(h.count) - 2;
    basePoints.resize(size_t(interior));
    glm::dvec2* pts = basePoints.data();
    const double* fr = halfFraction_.data() + h.begin + 1;
    pointsAtFractions(Curve(base), o.arcSamples, fr, interior, pts);
    pointsAtFractions(Curve(bulged), o.arcSamples, fr, interior, out);
    for (int i = 0; i < interior; ++i) out[i] -= glm::dvec2(pts[i].x, mirror * pts[i].y);
    return true;
  };

  // Scales the side's offsets so that its polyline reaches the target (secant from the
  // unmoved length), then adds them to the accumulator.
  const auto finish = [&](size_t hi, const Frame& f, const glm::dvec2* off) {
    const Half& h = halves_[hi];
    const uint32_t* hv = halfVertex_.data() + h.begin;
    const int interior = int(h.count) - 2;
    delta.resize(size_t(interior));
    for (int i = 0; i < interior; ++i) delta[size_t(i)] = off[i].x * f.ex + off[i].y * f.ey;
    const auto lengthAt = [&](double scale) {
      double l = 0.0;
      glm::dvec3 prev = f.w0;
      for (int i = 0; i < interior; ++i) {
        const glm::dvec3 q = glm::dvec3(positions[hv[i + 1]]) + scale * delta[size_t(i)];
        l += glm::length(q - prev);
        prev = q;
      }
      return l + glm::length(f.w1 - prev);
    };
    const double target = length[hi] + excess[hi];
    double s0 = 0.0, l0 = length[hi], s1 = 1.0, l1 = lengthAt(1.0);
    // Where the skin dips below the chord, a small lift first shortens the side: go further.
    while (!(l1 > length[hi]) && s1 < 16.0) {
      s0 = s1;
      l0 = l1;
      s1 *= 2.0;
      l1 = lengthAt(s1);
    }
    if (!(l1 > length[hi])) return false;  // these offsets cannot lengthen it: solve instead
    // Secant on g(s) = sqrt(L(s) − L(0)): the added length of a lift grows as its square, so
    // g is nearly linear and one or two steps reach the tolerance.
    const auto g = [&](double l) { return std::sqrt(std::max(l - length[hi], 0.0)); };
    const double gTarget = std::sqrt(excess[hi]);
    for (int iter = 0;
         iter < o.maxCorrections && std::abs(l1 - target) > o.lengthTolerance * target; ++iter) {
      const double g0 = g(l0), g1 = g(l1);
      if (!(std::abs(g1 - g0) > 1e-12)) break;
      const double s2 = std::clamp(s1 + (gTarget - g1) * (s1 - s0) / (g1 - g0), 0.0, 16.0);
      s0 = s1;
      l0 = l1;
      s1 = s2;
      l1 = lengthAt(s1);
    }
    if (!std::isfinite(l1)) return false;
    summary.maxLengthError = std::max(summary.maxLengthError, std::abs(l1 - target) / target);
    double depth = 0.0;
    for (int i = 0; i < interior; ++i) {
      const glm::dvec3 dd = s1 * delta[size_t(i)];
      depth = std::max(depth, glm::dot(dd, f.ey));
      const double w = glm::dot(dd, dd);
      const uint32_t slot = halfSlot_[h.begin + uint32_t(i) + 1];
      sum[slot] += w * dd;
      weight[slot] += w;
    }
    const uint32_t wrinkle = sections_[h.section].wrinkle;
    summary.maxDepth = std::max(summary.maxDepth, depth);
    summary.wrinkleDepth[wrinkle] = std::max(summary.wrinkleDepth[wrinkle], depth);
    sectionBulged[h.section] = 1;
    ++summary.halfSections;
    return true;
  };

  // Solved sides first, then the ones that interpolate them.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t hi = 0; hi < halves_.size(); ++hi) {
      const Half& h = halves_[hi];
      const bool interpolated = h.from != UINT32_MAX;
      if (!(excess[hi] > 0.0) || interpolated != (pass == 1)) continue;
      Frame f;
      if (!frame(positions, h, f)) {
        ++summary.skipped;
        continue;
      }
      glm::dvec2* off = offset.data() + h.begin + 1;
      const int interior = int(h.count) - 2;
      bool have = false;
      if (interpolated) {
        const glm::dvec2* a = offset.data() + halves_[h.from].begin + 1;
        const glm::dvec2* b = offset.data() + halves_[h.to].begin + 1;
        for (int i = 0; i < interior; ++i) {
          off[i] = (1.0 - h.t) * a[i] + h.t * b[i];
          have = have || off[i] != glm::dvec2(0.0);
        }
      }
      bool done = have && finish(hi, f, off);
      if (!done && solveOffsets(h, f, excess[hi], false, off)) done = finish(hi, f, off);
      if (!done && solveOffsets(h, f, excess[hi], true, off)) done = finish(hi, f, off);
      if (!done) {
        ++summary.skipped;
        continue;
      }
    }
  }

  for (size_t slot = 0; slot < slotVertex_.size(); ++slot) {
    if (!(weight[slot] > 0.0)) continue;
    const glm::dvec3 d = sum[slot] / weight[slot];
    glm::vec3& pos = positions[slotVertex_[slot]];
    const glm::vec3 moved = glm::vec3(glm::dvec3(pos) + d);
    if (!finite(glm::dvec3(moved)) || moved == pos) continue;
    pos = moved;
    ++summary.verticesMoved;
  }
  summary.sections = size_t(std::count(sectionBulged.begin(), sectionBulged.end(), 1));
  return summary;
}

std::vector<WrinkleStrain> WrinkleBulge::strain(const std::vector<glm::vec3>& positions) const {
  std::vector<WrinkleStrain> out(wrinkleIds_.size());
  std::vector<size_t> count(out.size(), 0);
  std::vector<double> sum(out.size(), 0.0);
  for (size_t k = 0; k < out.size(); ++k) out[k].id = wrinkleIds_[k];
  if (positions.size() != vertexCount_) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (WrinkleStrain& s : out) s.meanRatio = s.minRatio = s.maxRatio = nan;
    return out;
  }
  for (const BulgeCrossSection& sec : sections_) {
    const double chord = glm::length(glm::dvec3(positions[sec.vertices.back()]) -
                                     glm::dvec3(positions[sec.vertices.front()]));
    const double ratio = sec.restChord > 0.0 ? chord / sec.restChord : 1.0;
    WrinkleStrain& s = out[sec.wrinkle];
    if (count[sec.wrinkle] == 0) {
      s.minRatio = s.maxRatio = ratio;
    } else {
      s.minRatio = std::min(s.minRatio, ratio);
      s.maxRatio = std::max(s.maxRatio, ratio);
    }
    sum[sec.wrinkle] += ratio;
    ++count[sec.wrinkle];
  }
  for (size_t k = 0; k < out.size(); ++k)
    if (count[k] > 0) out[k].meanRatio = sum[k] / double(count[k]);
  return out;
}

}  // namespace mimic
