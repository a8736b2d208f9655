// Wrinkle bulges on the face (paper §5.2–5.3): the default face (reference mask, tessellated)
// and small sheets made here, checked for rest invariance, growth with age and compression,
// emphasis, asymmetry, arc length, degenerate input, mirror symmetry, tapering and strain.
#include "mimic/bulge/wrinkle_bulge.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <set>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "mimic/mask/mask_io.h"

namespace mimic {
namespace {

const MaskMesh& face() {
  static const MaskMesh mm = [] {
    Expected<MaskMesh> m = tessellateMask(referenceMask());
    EXPECT_TRUE(m.ok()) << m.error().message;
    return m.ok() ? std::move(m).value() : MaskMesh{};
  }();
  return mm;
}

const WrinkleBulge& faceBulge() {
  static const WrinkleBulge wb = [] {
    Expected<WrinkleBulge> b = WrinkleBulge::create(face(), referenceMask());
    EXPECT_TRUE(b.ok()) << b.error().message;
    return std::move(b).value();
  }();
  return wb;
}

size_t wrinkleIndex(const std::string& id) {
  const auto& w = referenceMask().wrinkles;
  for (size_t k = 0; k < w.size(); ++k)
    if (w[k].id == id) return k;
  ADD_FAILURE() << "no wrinkle " << id;
  return 0;
}

BulgeParams atAge(double age) {
  BulgeParams p;
  p.age = age;
  return p;
}

double polyline(const std::vector<glm::vec3>& p, const std::vector<uint32_t>& v) {
  double l = 0.0;
  for (size_t i = 1; i < v.size(); ++i)
    l += glm::length(glm::dvec3(p[v[i]]) - glm::dvec3(p[v[i - 1]]));
  return l;
}

// A sheet: a columns × rows grid at `step` mm, shaped by `shape(x, y)`, with one wrinkle along
// the middle row (kind, width), as a MaskMesh and a mask holding just that wrinkle.
struct Sheet {
  MaskMesh mesh;
  WrinkleMask mask;
};

Sheet makeSheet(BulgeKind kind, const std::function<glm::dvec3(double, double)>& shape,
                int columns = 41, int rows = 25, double step = 0.5, double width = 4.0) {
  Sheet s;
  MaskMesh& m = s.mesh;
  m.columns = columns;
  m.rows = rows;
  for (int c = 0; c < columns; ++c) m.uSamples.push_back(c);
  for (int r = 0; r < rows; ++r) m.vSamples.push_back(r);
  const double x0 = -0.5 * (columns - 1) * step, y0 = -0.5 * (rows - 1) * step;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const double x = x0 + c * step, y = y0 + r * step, h = 1e-4;
      const glm::dvec3 p = shape(x, y);
      const glm::dvec3 n = glm::normalize(
          glm::cross(shape(x + h, y) - shape(x - h, y), shape(x, y + h) - shape(x, y - h)));
      m.mesh.positions.push_back(glm::vec3(p));
      m.mesh.normals.push_back(glm::vec3(n));
      m.mesh.uvs.push_back(glm::vec2(float(c), float(r)));
    }
  }
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < columns; ++c) {
      const uint32_t a = m.vertex(c, r), b = m.vertex(c + 1, r), cc = m.vertex(c, r + 1),
                     d = m.vertex(c + 1, r + 1);
      m.mesh.triangles.push_back({a, b, d});
      m.mesh.triangles.push_back({a, d, cc});
    }
  }
  WrinkleVertices wv{"line", {}};
  for (int c = 0; c < columns; ++c) wv.vertices.push_back(m.vertex(c, rows / 2));
  m.wrinkles.push_back(wv);
  Wrinkle w;
  w.id = "line";
  w.axis = IsoAxis::V;
  w.kind = kind;
  w.width = width;
  s.mask.wrinkles.push_back(w);
  return s;
}

glm::dvec3 flat(double x, double y) {
  return {x, y, 0.0};
}
// Convex across the wrinkle (a forehead: a cylinder about the x axis, radius 40 mm).
glm::dvec3 curvedAcross(double x, double y) {
  const double r = 40.0;
  return {x, r * std::sin(y / r), r * std::cos(y / r) - r};
}

WrinkleBulge makeBulge(const Sheet& s, const WrinkleBulgeOptions& o = {}) {
  Expected<WrinkleBulge> b = WrinkleBulge::create(s.mesh, s.mask, o);
  EXPECT_TRUE(b.ok()) << b.error().message;
  return std::move(b).value();
}

// Moves every vertex toward the wrinkle row across the furrow: y scaled by `factor`.
std::vector<glm::vec3> compressedAcross(const Sheet& s, double factor) {
  std::vector<glm::vec3> p = s.mesh.mesh.positions;
  const float yw = p[s.mesh.wrinkles[0].vertices[0]].y;
  for (glm::vec3& q : p) q.y = yw + float(factor) * (q.y - yw);
  return p;
}

TEST(WrinkleBulge, DefaultFaceLayout) {
  const WrinkleBulge& wb = faceBulge();
  ASSERT_EQ(face().wrinkles.size(), referenceMask().wrinkles.size());
  std::vector<size_t> perWrinkle(referenceMask().wrinkles.size(), 0);
  for (const BulgeCrossSection& s : wb.crossSections()) {
    ++perWrinkle[s.wrinkle];
    ASSERT_LT(s.centerIndex, s.vertices.size());
    EXPECT_EQ(s.vertices[s.centerIndex], s.center);
    EXPECT_GT(s.restLength, 0.0);
    EXPECT_LE(s.restChord, s.restLength + 1e-9);
    // About the wrinkle's width across; at least two grid steps a side, which is more than
    // width/2 where the grid is coarse (about 1.5 mm beside the crow's feet).
    const double width = referenceMask().wrinkles[s.wrinkle].width;
    EXPECT_GT(s.restLength, 0.4 * width) << referenceMask().wrinkles[s.wrinkle].id;
    EXPECT_LT(s.restLength, 2.5 * width) << referenceMask().wrinkles[s.wrinkle].id;
    // A side has two steps or more, or none where the grid is too coarse for the wrinkle.
    const size_t below = s.centerIndex, above = s.vertices.size() - 1 - s.centerIndex;
    EXPECT_TRUE(below == 0 || below >= 2) << below;
    EXPECT_TRUE(above == 0 || above >= 2) << above;
    EXPECT_GE(below + above, 2u);
  }
  for (size_t k = 0; k < perWrinkle.size(); ++k)
    EXPECT_EQ(perWrinkle[k], face().wrinkles[k].vertices.size()) << referenceMask().wrinkles[k].id;
}

TEST(WrinkleBulge, NoBulgeBelowAge0AtRestBitExact) {
  const std::vector<glm::vec3>& rest = face().mesh.positions;
  for (double age : {0.0, 20.0, 34.9, 35.0}) {
    std::vector<glm::vec3> p = rest;
    const BulgeSummary s = faceBulge().apply(p, atAge(age));
    EXPECT_TRUE(s.ok) << s.message;
    EXPECT_EQ(s.verticesMoved, 0u);
    EXPECT_EQ(s.maxDepth, 0.0);
    EXPECT_EQ(std::memcmp(p.data(), rest.data(), p.size() * sizeof(glm::vec3)), 0) << age;
  }
}

TEST(WrinkleBulge, DepthGrowsMonotonicallyWithAge) {
  const std::vector<std::string> ids = {"forehead_1", "crows_feet_l_1", "nasolabial_l",
                                        "glabella_vertical_r"};
  std::vector<double> last(ids.size(), 0.0);
  double lastMax = 0.0;
  for (double age : {40.0, 50.0, 60.0, 70.0, 80.0, 90.0}) {
    std::vector<glm::vec3> p = face().mesh.positions;
    const BulgeSummary s = faceBulge().apply(p, atAge(age));
    ASSERT_TRUE(s.ok) << s.message;
    EXPECT_GT(s.maxDepth, lastMax + 0.02) << age;
    EXPECT_LT(s.maxDepth, 3.0) << age;  // folds, not spikes
    lastMax = s.maxDepth;
    for (size_t i = 0; i < ids.size(); ++i) {
      const double d = s.wrinkleDepth[wrinkleIndex(ids[i])];
      EXPECT_GT(d, last[i]) << ids[i] << " at " << age;
      last[i] = d;
    }
    EXPECT_EQ(s.skipped, 0u);
    EXPECT_LE(s.maxLengthError, 2e-3);
  }
}

TEST(WrinkleBulge, DepthGrowsMonotonicallyWithCompression) {
  const Sheet s = makeSheet(BulgeKind::Symmetric, curvedAcross);
  const WrinkleBulge wb = makeBulge(s);
  double last = -1.0;
  for (double factor : {1.0, 0.97, 0.93, 0.88, 0.82}) {
    std::vector<glm::vec3> p = compressedAcross(s, factor);
    const std::vector<glm::vec3> before = p;
    const BulgeSummary sum = wb.apply(p, atAge(30.0));  // below AGE0: compression alone
    ASSERT_TRUE(sum.ok) << sum.message;
    if (factor == 1.0) {
      EXPECT_EQ(sum.maxDepth, 0.0);
      EXPECT_EQ(p, before);
    } else {
      EXPECT_GT(sum.maxDepth, last + 0.02) << factor;
    }
    last = sum.maxDepth;
  }
  // Age and compression add up.
  std::vector<glm::vec3> young = compressedAcross(s, 0.9), old = young;
  const double d30 = wb.apply(young, atAge(30.0)).maxDepth;
  const double d70 = wb.apply(old, atAge(70.0)).maxDepth;
  EXPECT_GT(d70, d30 + 0.02);
}

TEST(WrinkleBulge, CrossSectionArcLengthEqualsDReal) {
  for (auto shape : {flat, curvedAcross}) {
    const Sheet s = makeSheet(BulgeKind::Symmetric, shape);
    const WrinkleBulge wb = makeBulge(s);
    const SkinAgeParameters skin;
    for (double age : {50.0, 70.0, 90.0}) {
      std::vector<glm::vec3> p = s.mesh.mesh.positions;
      ASSERT_TRUE(wb.apply(p, atAge(age)).ok);
      size_t checked = 0;
      for (const BulgeCrossSection& sec : wb.crossSections()) {
        // d_real of eq. 10, tapered toward the wrinkle's ends.
        const double dReal =
            sec.restLength * (1.0 + sec.taper * (dilatationFactor(skin, age) - 1.0));
        const double after = polyline(p, sec.vertices);
        EXPECT_NEAR(after / dReal, 1.0, 0.01) << "age " << age << " section " << sec.center;
        if (sec.taper == 1.0) {
          EXPECT_GT(after, sec.restLength * 1.01);
          ++checked;
        }
      }
      EXPECT_GT(checked, 5u);
    }
  }
  // On the default face, the sections no other wrinkle's section touches.
  std::vector<glm::vec3> p = face().mesh.positions;
  ASSERT_TRUE(faceBulge().apply(p, atAge(70.0)).ok);
  std::vector<int> owners(p.size(), 0);
  for (const BulgeCrossSection& sec : faceBulge().crossSections())
    for (uint32_t v : std::set<uint32_t>(sec.vertices.begin(), sec.vertices.end())) ++owners[v];
  size_t checked = 0;
  for (const BulgeCrossSection& sec : faceBulge().crossSections()) {
    if (std::any_of(sec.vertices.begin(), sec.vertices.end(),
                    [&](uint32_t v) { return owners[v] > 1; }))
      continue;
    const double e = referenceMask().wrinkles[sec.wrinkle].emphasis;
    const double dReal =
        sec.restLength * (1.0 + sec.taper * (dilatationFactor(SkinAgeParameters{}, 70.0, e) - 1.0));
    EXPECT_NEAR(polyline(p, sec.vertices) / dReal, 1.0, 0.01)
        << referenceMask().wrinkles[sec.wrinkle].id << " section " << sec.center;
    ++checked;
  }
  EXPECT_GT(checked, 300u);
}

TEST(WrinkleBulge, EmphasisZeroRemovesAWrinkle) {
  const size_t k = wrinkleIndex("crows_feet_l_2");
  BulgeParams params = atAge(70.0);
  for (const Wrinkle& w : referenceMask().wrinkles) params.emphasis.push_back(w.emphasis);
  std::vector<glm::vec3> with = face().mesh.positions, without = with;
  const BulgeSummary on = faceBulge().apply(with, params);
  params.emphasis[k] = 0.0;
  const BulgeSummary off = faceBulge().apply(without, params);
  ASSERT_TRUE(on.ok && off.ok);
  EXPECT_GT(on.wrinkleDepth[k], 0.1);
  EXPECT_EQ(off.wrinkleDepth[k], 0.0);
  // Its sections' middle vertices no longer move, except where a neighbour's sections reach.
  std::set<uint32_t> others;
  for (const BulgeCrossSection& sec : faceBulge().crossSections())
    if (sec.wrinkle != k) others.insert(sec.vertices.begin(), sec.vertices.end());
  size_t still = 0, moved = 0;
  for (const BulgeCrossSection& sec : faceBulge().crossSections()) {
    if (sec.wrinkle != k) continue;
    for (uint32_t v : sec.vertices) {
      if (others.count(v)) continue;
      EXPECT_EQ(without[v], face().mesh.positions[v]);
      ++still;
      moved += with[v] != face().mesh.positions[v];
    }
  }
  EXPECT_GT(still, 20u);
  EXPECT_GT(moved, 10u);
  // The other wrinkles are untouched by that choice.
  EXPECT_EQ(off.wrinkleDepth[wrinkleIndex("forehead_1")],
            on.wrinkleDepth[wrinkleIndex("forehead_1")]);
}

// Heights of the section through the middle of the sheet's wrinkle, above its rest chord,
// from P0 to P1.
std::vector<double> middleProfile(const Sheet& s, const WrinkleBulge& wb,
                                  const std::vector<glm::vec3>& p, size_t* centerIndex) {
  const BulgeCrossSection& sec = wb.crossSections()[wb.crossSections().size() / 2];
  std::vector<double> h;
  for (uint32_t v : sec.vertices) h.push_back(double(p[v].z) - double(s.mesh.mesh.positions[v].z));
  *centerIndex = sec.centerIndex;
  return h;
}

TEST(WrinkleBulge, SymmetricWrinklesRollAlikeOnBothSides) {
  const Sheet s = makeSheet(BulgeKind::Symmetric, flat);
  const WrinkleBulge wb = makeBulge(s);
  std::vector<glm::vec3> p = s.mesh.mesh.positions;
  ASSERT_TRUE(wb.apply(p, atAge(80.0)).ok);
  size_t c = 0;
  const std::vector<double> h = middleProfile(s, wb, p, &c);
  ASSERT_EQ(c, (h.size() - 1) / 2);
  EXPECT_EQ(h[c], 0.0);  // the furrow line stays; the skin beside it rolls out
  for (size_t i = 1; i < c; ++i) {
    EXPECT_GT(h[c - i], 0.05);
    EXPECT_NEAR(h[c - i], h[c + i], 1e-5);
  }
  EXPECT_EQ(h.front(), 0.0);
  EXPECT_EQ(h.back(), 0.0);
}

TEST(WrinkleBulge, AsymmetricWrinklesAreAsymmetric) {
  const Sheet s = makeSheet(BulgeKind::Asymmetric, flat, 41, 41, 0.25);
  const WrinkleBulge wb = makeBulge(s);
  std::vector<glm::vec3> p = s.mesh.mesh.positions;
  ASSERT_TRUE(wb.apply(p, atAge(80.0)).ok);
  size_t c = 0;
  const std::vector<double> h = middleProfile(s, wb, p, &c);
  // A fold across v rolls on its upper side only (the overhang), steep at the furrow and
  // shallow away from it: the crest sits nearer the furrow than the middle of the roll.
  for (size_t i = 0; i < c; ++i) EXPECT_EQ(h[i], 0.0);
  const size_t n = h.size() - 1 - c;
  ASSERT_GE(n, 4u);
  const size_t crest = size_t(std::max_element(h.begin(), h.end()) - h.begin());
  EXPECT_GT(h[crest], 0.1);
  EXPECT_LT(crest - c, n / 2) << "crest " << crest - c << " of " << n;
  const double rise = h[c + 1] - h[c], fall = h[c + n - 1] - h[c + n];
  EXPECT_GT(rise, 1.3 * fall);

  // On the default face the nasolabial fold rolls on the cheek side only.
  std::vector<glm::vec3> q = face().mesh.positions;
  ASSERT_TRUE(faceBulge().apply(q, atAge(80.0)).ok);
  const size_t k = wrinkleIndex("nasolabial_l");
  for (const BulgeCrossSection& sec : faceBulge().crossSections()) {
    if (sec.wrinkle != k) continue;
    EXPECT_FALSE(sec.rollBelow);
    EXPECT_TRUE(sec.rollAbove);
    // +u is the subject's left, away from the midline for the left fold.
    EXPECT_GT(face().mesh.positions[sec.vertices.back()].x, face().mesh.positions[sec.center].x);
  }
}

TEST(WrinkleBulge, NoNaNForDegenerateInput) {
  const Sheet s = makeSheet(BulgeKind::Symmetric, curvedAcross);
  const WrinkleBulge wb = makeBulge(s);
  const auto allFinite = [](const std::vector<glm::vec3>& p) {
    return std::all_of(p.begin(), p.end(), [](const glm::vec3& q) {
      return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
    });
  };
  // No normal at the furrow vertex (its neighbours along the line on top of it): skipped.
  std::vector<glm::vec3> p = s.mesh.mesh.positions;
  const BulgeCrossSection& sec = wb.crossSections()[20];
  p[sec.center - 1] = p[sec.center + 1] = p[sec.center];
  BulgeSummary sum = wb.apply(p, atAge(70.0));
  EXPECT_TRUE(sum.ok);
  EXPECT_GT(sum.skipped, 0u);
  EXPECT_TRUE(allFinite(p));
  // A whole section collapsed onto W (P0 = P1 = W): nothing to lengthen, nothing moves there.
  p = s.mesh.mesh.positions;
  for (uint32_t v : sec.vertices) p[v] = p[sec.center];
  sum = wb.apply(p, atAge(70.0));
  EXPECT_TRUE(allFinite(p));
  for (uint32_t v : sec.vertices) EXPECT_EQ(p[v], p[sec.center]);
  // Extreme ages and emphasis: capped, finite.
  for (double age : {1e3, 1e9, 1e300}) {
    p = s.mesh.mesh.positions;
    BulgeParams params = atAge(age);
    params.emphasis = {1e6};
    sum = wb.apply(p, params);
    EXPECT_TRUE(sum.ok) << sum.message;
    EXPECT_TRUE(allFinite(p)) << age;
    EXPECT_LT(sum.maxDepth, 10.0);
  }
  // Everything collapsed to one point, and a NaN vertex: skipped, nothing new is NaN.
  p.assign(p.size(), glm::vec3(1.0f));
  sum = wb.apply(p, atAge(80.0));
  EXPECT_TRUE(allFinite(p));
  EXPECT_EQ(sum.verticesMoved, 0u);
  p = s.mesh.mesh.positions;
  p[sec.vertices[1]] = glm::vec3(NAN);
  sum = wb.apply(p, atAge(80.0));
  for (size_t i = 0; i < p.size(); ++i) {
    if (i != sec.vertices[1]) {
      ASSERT_TRUE(std::isfinite(p[i].x) && std::isfinite(p[i].z)) << i;
    }
  }
  // Bad parameters: refused, positions untouched.
  const std::vector<glm::vec3> rest = s.mesh.mesh.positions;
  for (BulgeParams bad : {atAge(-1.0), atAge(NAN), atAge(INFINITY)}) {
    p = rest;
    sum = wb.apply(p, bad);
    EXPECT_FALSE(sum.ok);
    EXPECT_NE(sum.message.find("age"), std::string::npos) << sum.message;
    EXPECT_EQ(p, rest);
  }
  BulgeParams badEmphasis = atAge(70.0);
  badEmphasis.emphasis = {1.0, 2.0};
  p = rest;
  EXPECT_FALSE(wb.apply(p, badEmphasis).ok);
  badEmphasis.emphasis = {-1.0};
  sum = wb.apply(p, badEmphasis);
  EXPECT_FALSE(sum.ok);
  EXPECT_NE(sum.message.find("'line'"), std::string::npos) << sum.message;
  BulgeParams badSkin = atAge(70.0);
  badSkin.skin.ageMax = 10.0;
  EXPECT_FALSE(wb.apply(p, badSkin).ok);
  EXPECT_EQ(p, rest);
  std::vector<glm::vec3> wrongSize(3, glm::vec3(0.0f));
  sum = wb.apply(wrongSize, atAge(70.0));
  EXPECT_FALSE(sum.ok);
  EXPECT_NE(sum.message.find("vertices"), std::string::npos);
}

TEST(WrinkleBulge, LeftRightMirrorSymmetryOnTheDefaultFace) {
  const MaskMesh& m = face();
  std::vector<glm::vec3> p = m.mesh.positions;
  ASSERT_TRUE(faceBulge().apply(p, atAge(70.0)).ok);
  double worst = 0.0, largest = 0.0;
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.columns; ++c) {
      const uint32_t a = m.vertex(c, r), b = m.vertex(m.columns - 1 - c, r);
      glm::dvec3 da = glm::dvec3(p[a]) - glm::dvec3(m.mesh.positions[a]);
      const glm::dvec3 db = glm::dvec3(p[b]) - glm::dvec3(m.mesh.positions[b]);
      da.x = -da.x;
      worst = std::max(worst, glm::length(da - db));
      largest = std::max(largest, glm::length(db));
    }
  }
  EXPECT_GT(largest, 0.3);
  EXPECT_LT(worst, 2e-3) << "largest displacement " << largest;
}

TEST(WrinkleBulge, TapersToNothingAtTheEndsAndVariesSmoothlyAlong) {
  const Sheet s = makeSheet(BulgeKind::Symmetric, flat);
  const WrinkleBulge wb = makeBulge(s);
  std::vector<glm::vec3> p = s.mesh.mesh.positions;
  ASSERT_TRUE(wb.apply(p, atAge(80.0)).ok);
  // Height of the first in-between vertex above the furrow, section by section.
  std::vector<double> h;
  for (const BulgeCrossSection& sec : wb.crossSections())
    h.push_back(double(p[sec.vertices[sec.centerIndex + 1]].z));
  EXPECT_EQ(h.front(), 0.0);
  EXPECT_EQ(h.back(), 0.0);
  const double top = *std::max_element(h.begin(), h.end());
  EXPECT_GT(top, 0.05);
  for (size_t i = 1; i < h.size(); ++i) EXPECT_LT(std::abs(h[i] - h[i - 1]), 0.2 * top) << i;
  // Rising over the first taper, flat in the middle.
  for (size_t i = 1; i < h.size() / 4; ++i) EXPECT_GE(h[i], h[i - 1] - 1e-9) << i;
  EXPECT_NEAR(h[h.size() / 2], top, 1e-2 * top);  // interpolated sections: within 1 %
}

TEST(WrinkleBulge, StrainIsOneAtRestAndBelowOneWhenCompressed) {
  for (const WrinkleStrain& st : faceBulge().strain(face().mesh.positions)) {
    EXPECT_NEAR(st.meanRatio, 1.0, 1e-6) << st.id;
    EXPECT_NEAR(st.minRatio, 1.0, 1e-6) << st.id;
    EXPECT_NEAR(st.maxRatio, 1.0, 1e-6) << st.id;
  }
  const Sheet s = makeSheet(BulgeKind::Symmetric, flat);
  const WrinkleBulge wb = makeBulge(s);
  const std::vector<WrinkleStrain> st = wb.strain(compressedAcross(s, 0.9));
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].id, "line");
  EXPECT_NEAR(st[0].meanRatio, 0.9, 1e-4);
  EXPECT_NEAR(st[0].maxRatio, 0.9, 1e-4);
  // Stretch along the line does not compress across it.
  std::vector<glm::vec3> along = s.mesh.mesh.positions;
  for (glm::vec3& q : along) q.x *= 1.2f;
  EXPECT_NEAR(wb.strain(along)[0].meanRatio, 1.0, 1e-4);
  // On the face, squeezing the forehead vertically (about forehead_2) compresses its lines.
  std::vector<glm::vec3> f = face().mesh.positions;
  const float pivot = f[face().findWrinkle("forehead_2")->vertices[40]].y;
  for (glm::vec3& q : f)
    if (q.y > pivot - 20.0f) q.y = std::max(pivot - 20.0f, pivot + 0.9f * (q.y - pivot));
  const std::vector<WrinkleStrain> fs = faceBulge().strain(f);
  EXPECT_LT(fs[wrinkleIndex("forehead_2")].maxRatio, 0.95);
  EXPECT_NEAR(fs[wrinkleIndex("nasolabial_l")].meanRatio, 1.0, 1e-6);
  EXPECT_TRUE(std::isnan(wb.strain({})[0].meanRatio));
}

TEST(WrinkleBulge, CreateRefusesBadOptionsAndMismatchedMasks) {
  const Sheet s = makeSheet(BulgeKind::Symmetric, flat);
  WrinkleBulgeOptions o;
  o.taperFraction = 0.0;
  Expected<WrinkleBulge> b = WrinkleBulge::create(s.mesh, s.mask, o);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("taperFraction"), std::string::npos) << b.error().message;
  o = {};
  o.symmetricTable.alphaMax = 1.0;
  EXPECT_FALSE(WrinkleBulge::create(s.mesh, s.mask, o).ok());
  o = {};
  o.arcSamples = 1000;
  EXPECT_FALSE(WrinkleBulge::create(s.mesh, s.mask, o).ok());

  Sheet renamed = s;
  renamed.mask.wrinkles[0].id = "other";
  b = WrinkleBulge::create(renamed.mesh, renamed.mask);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("'other'"), std::string::npos) << b.error().message;
  Sheet extra = s;
  extra.mask.wrinkles.push_back(extra.mask.wrinkles[0]);
  EXPECT_FALSE(WrinkleBulge::create(extra.mesh, extra.mask).ok());
  Sheet notGrid = s;
  notGrid.mesh.columns += 1;
  EXPECT_FALSE(WrinkleBulge::create(notGrid.mesh, notGrid.mask).ok());
  Sheet scattered = s;
  std::swap(scattered.mesh.wrinkles[0].vertices[1], scattered.mesh.wrinkles[0].vertices[5]);
  EXPECT_FALSE(WrinkleBulge::create(scattered.mesh, scattered.mask).ok());
}

TEST(WrinkleBulge, EverySectionSolvedGivesTheSameFolds) {
  // Interpolating between solved sections (the default) against solving every one.
  const Sheet s = makeSheet(BulgeKind::Symmetric, curvedAcross, 61, 25, 0.4);
  WrinkleBulgeOptions every;
  every.sectionSpacing = 0.0;
  const WrinkleBulge a = makeBulge(s), b = makeBulge(s, every);
  std::vector<glm::vec3> pa = compressedAcross(s, 0.95), pb = pa;
  const BulgeSummary sa = a.apply(pa, atAge(70.0)), sb = b.apply(pb, atAge(70.0));
  EXPECT_LT(sa.solves, sb.solves);
  EXPECT_NEAR(sa.maxDepth, sb.maxDepth, 0.02 * sb.maxDepth);
  double worst = 0.0;
  for (size_t i = 0; i < pa.size(); ++i)
    worst = std::max(worst, double(glm::length(pa[i] - pb[i])));
  EXPECT_LT(worst, 0.05 * sb.maxDepth);
}

}  // namespace
}  // namespace mimic

namespace mimic {
namespace {

TEST(WrinkleBulge, WorksOnOtherTessellationsOfTheMask) {
  // `mimic pose --density/--refinement` builds coarser or finer sprung meshes.
  for (auto [samples, refinement] : {std::pair{1, 1}, std::pair{2, 1}, std::pair{4, 3}}) {
    TessellationOptions t;
    t.samplesPerPatch = samples;
    t.wrinkleRefinement = refinement;
    const MaskMesh m = tessellateMask(referenceMask(), t).value();
    Expected<WrinkleBulge> wb = WrinkleBulge::create(m, referenceMask());
    ASSERT_TRUE(wb.ok()) << wb.error().message;
    std::vector<glm::vec3> p = m.mesh.positions;
    const BulgeSummary s = wb->apply(p, atAge(70.0));
    EXPECT_TRUE(s.ok) << s.message;
    EXPECT_EQ(s.skipped, 0u) << samples << "/" << refinement;
    if (samples > 1) {
      EXPECT_GT(s.maxDepth, 0.2) << samples << "/" << refinement;
    }
    EXPECT_LT(s.maxDepth, 3.0) << samples << "/" << refinement;
    EXPECT_LE(s.maxLengthError, 2e-3) << samples << "/" << refinement;
  }
}

}  // namespace
}  // namespace mimic
