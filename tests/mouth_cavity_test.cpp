#include "mimic/mask/mouth_cavity.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "mimic/geometry/bvh.h"
#include "mimic/mask/mask_io.h"
#include "mimic/sim/face_rig.h"

namespace mimic {
namespace {

using ::testing::HasSubstr;

const MaskMesh& face() {
  static const MaskMesh mm = *tessellateMask(referenceMask());
  return mm;
}

const MouthCavity& cavity() {
  static const MouthCavity c = *MouthCavity::create(face());
  return c;
}

using Edge = std::pair<uint32_t, uint32_t>;

// Directed edges used by exactly one triangle (a surface's rim, with its orientation).
std::set<Edge> rim(const std::vector<std::array<uint32_t, 3>>& tris) {
  std::map<Edge, int> count;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ++count[{t[k], t[(k + 1) % 3]}];
  std::set<Edge> out;
  for (const auto& [e, n] : count)
    if (n == 1 && !count.count({e.second, e.first})) out.insert(e);
  return out;
}

glm::vec3 lipMiddle(const MaskMesh& mm) {
  const MouthSlit& s = *mm.mouth;
  const int c = (s.firstColumn + s.lastColumn) / 2;
  return 0.5f *
         (mm.mesh.positions[mm.vertex(c, s.row)] + mm.mesh.positions[mm.vertex(c, s.row - 1)]);
}

TEST(MouthCavity, ReplacesTheStripOnTheSameRimAndNumbersItsVerticesAfterTheSkin) {
  const MaskMesh& mm = face();
  const MouthCavity& c = cavity();
  ASSERT_TRUE(mm.mouth);
  const MouthSlit& s = *mm.mouth;
  const int m = MouthCavityOptions{}.rings;
  EXPECT_EQ(c.skinVertexCount(), mm.mesh.vertexCount());
  // Columns between the corners; the two gaps beside the corners are fans of 2m + 1.
  const size_t gaps = size_t(s.lastColumn - s.firstColumn);
  EXPECT_EQ(c.vertexCount(), (gaps - 1) * size_t(2 * m - 1));
  EXPECT_EQ(c.triangles().size(), (gaps - 2) * size_t(4 * m) + 2 * size_t(2 * m + 1));
  for (const auto& t : c.triangles())
    for (uint32_t v : t) EXPECT_LT(v, c.skinVertexCount() + c.vertexCount());
  // The same rim as the strip, with the same orientation: the skin and the cavity together
  // are as closed and as consistently oriented as the skin and the strip.
  EXPECT_EQ(rim(c.triangles()), rim(mm.mouthTriangles));
  std::vector<std::array<uint32_t, 3>> all = mm.mesh.triangles;
  all.insert(all.end(), c.triangles().begin(), c.triangles().end());
  EXPECT_EQ(countNonManifoldEdges(all), 0u);
  EXPECT_EQ(c.shade().size(), c.vertexCount());
  EXPECT_EQ(c.uvs().size(), c.vertexCount());
}

TEST(MouthCavity, GoesBackIntoTheHeadByTheDepthScaledToTheMouthsWidth) {
  const MaskMesh& mm = face();
  const MouthCavity& c = cavity();
  const MouthSlit& s = *mm.mouth;
  const float width = glm::length(mm.mesh.positions[mm.vertex(s.lastColumn, s.row)] -
                                  mm.mesh.positions[mm.vertex(s.firstColumn, s.row)]);
  EXPECT_GT(width, 30.0f);  // a mouth, in mm
  const glm::vec3 mid = lipMiddle(mm);
  float deepest = 0.0f, highest = -1e9f, lowest = 1e9f;
  for (const glm::vec3& x : c.restPositions()) {
    deepest = std::max(deepest, mid.z - x.z);  // the face looks toward +Z
    highest = std::max(highest, x.y - mid.y);
    lowest = std::min(lowest, x.y - mid.y);
    EXPECT_LE(x.z, mid.z + 0.5f * width * 0.2f);  // nothing in front of the lips
  }
  const MouthCavityOptions o;
  EXPECT_NEAR(deepest, o.depth * width, 0.08f * width);
  // The roof above the upper lip, the floor below the lower: by about the roof's share.
  EXPECT_GT(highest, 0.5f * o.roof * width);
  EXPECT_LT(lowest, -0.5f * o.roof * width);
  // Placed on the rest skin, it is its rest shape.
  std::vector<glm::vec3> placed;
  c.place(mm.mesh.positions, &placed);
  ASSERT_EQ(placed.size(), c.vertexCount());
  for (size_t i = 0; i < placed.size(); ++i)
    EXPECT_LT(glm::length(placed[i] - c.restPositions()[i]), 1e-4f) << i;
}

TEST(MouthCavity, IsMirrorSymmetricOnTheSymmetricFace) {
  const std::vector<glm::vec3>& x = cavity().restPositions();
  for (const glm::vec3& p : x) {
    float best = 1e9f;
    for (const glm::vec3& q : x) best = std::min(best, glm::length(q - glm::vec3(-p.x, p.y, p.z)));
    EXPECT_LT(best, 1e-3f) << p.x << " " << p.y << " " << p.z;
  }
}

TEST(MouthCavity, NormalsFaceIntoTheMouthAndTheBackIsDarker) {
  const MaskMesh& mm = face();
  const MouthCavity& c = cavity();
  std::vector<glm::vec3> all = mm.mesh.positions;
  all.insert(all.end(), c.restPositions().begin(), c.restPositions().end());
  const std::vector<glm::vec3> n = c.normals(all);
  ASSERT_EQ(n.size(), c.vertexCount());
  const MouthSlit& s = *mm.mouth;
  const int m = MouthCavityOptions{}.rings, per = 2 * m - 1;
  const size_t middle = size_t((s.lastColumn - s.firstColumn) / 2 - 1) * size_t(per);
  // Profile index j = 1 .. 2m - 1 is own vertex middle + j - 1: floor, back wall, roof.
  EXPECT_GT(n[middle + size_t(m / 2) - 1].y, 0.5f);       // the floor faces up
  EXPECT_GT(n[middle + size_t(m - 1)].z, 0.9f);           // the back wall faces the front
  EXPECT_LT(n[middle + size_t(m + m / 2) - 1].y, -0.5f);  // the roof faces down
  for (const glm::vec3& v : n) EXPECT_NEAR(glm::length(v), 1.0f, 1e-5f);
  const auto [lo, hi] = std::minmax_element(c.shade().begin(), c.shade().end());
  EXPECT_NEAR(*lo, MouthCavityOptions{}.backShade, 0.01f);
  EXPECT_EQ(lo - c.shade().begin(), long(middle + size_t(m - 1)));  // darkest: the back seam
  EXPECT_LE(*hi, 1.0f);
}

TEST(MouthCavity, FollowsARigidMotionOfTheWholeFaceExactly) {
  const MaskMesh& mm = face();
  const MouthCavity& c = cavity();
  const glm::mat4 t = glm::translate(glm::mat4(1.0f), glm::vec3(12.0f, -30.0f, 7.0f)) *
                      glm::rotate(glm::mat4(1.0f), 0.6f, glm::normalize(glm::vec3(1, 2, 0.5f)));
  std::vector<glm::vec3> moved(mm.mesh.positions.size());
  for (size_t i = 0; i < moved.size(); ++i)
    moved[i] = glm::vec3(t * glm::vec4(mm.mesh.positions[i], 1.0f));
  std::vector<glm::vec3> placed;
  c.place(moved, &placed);
  for (size_t i = 0; i < placed.size(); ++i)
    EXPECT_LT(glm::length(placed[i] - glm::vec3(t * glm::vec4(c.restPositions()[i], 1.0f))), 2e-3f)
        << i;
}

TEST(MouthCavity, TheLowerHalfMovesWithTheJawAndTheUpperWithTheUpperLip) {
  // Turn everything below the mouth line (the lower lip, the chin) about an axis across the
  // head behind and above the mouth, as the mandible turns: the upper half must stay, the
  // lower half turn with it, the rim stay on the lips and the back seam stretch between.
  const MaskMesh& mm = face();
  const MouthCavity& c = cavity();
  const MouthSlit& s = *mm.mouth;
  const glm::vec3 pivot = lipMiddle(mm) + glm::vec3(0.0f, 30.0f, -80.0f);
  const glm::mat4 jaw = glm::translate(glm::mat4(1.0f), pivot) *
                        glm::rotate(glm::mat4(1.0f), 0.25f, glm::vec3(1, 0, 0)) *
                        glm::translate(glm::mat4(1.0f), -pivot);
  std::vector<glm::vec3> skin = mm.mesh.positions;
  for (int r = 0; r < s.row; ++r)
    for (int col = 0; col < mm.columns; ++col) {
      glm::vec3& x = skin[mm.vertex(col, r)];
      x = glm::vec3(jaw * glm::vec4(x, 1.0f));
    }
  std::vector<glm::vec3> placed;
  c.place(skin, &placed);
  const int m = MouthCavityOptions{}.rings, per = 2 * m - 1;
  double seamGap = 0.0;
  for (size_t i = 0; i < placed.size(); ++i) {
    const int j = int(i % size_t(per)) + 1;
    const glm::vec3 rest = c.restPositions()[i];
    if (j > m) {
      EXPECT_LT(glm::length(placed[i] - rest), 1e-3f) << i;  // the upper half stays
      EXPECT_EQ(c.lowerWeight()[i], 0.0f);
    } else if (j < m) {
      EXPECT_LT(glm::length(placed[i] - glm::vec3(jaw * glm::vec4(rest, 1.0f))), 0.05f) << i;
      EXPECT_EQ(c.lowerWeight()[i], 1.0f);
    } else {
      const glm::vec3 mean = 0.5f * (rest + glm::vec3(jaw * glm::vec4(rest, 1.0f)));
      EXPECT_LT(glm::length(placed[i] - mean), 0.05f) << i;
      seamGap = std::max(seamGap, double(glm::length(placed[i] - rest)));
    }
  }
  EXPECT_GT(seamGap, 2.0);  // the back really moved
  // With the skin: the opening is closed by the cavity, nothing is left out at the rim.
  std::vector<glm::vec3> all = skin;
  all.insert(all.end(), placed.begin(), placed.end());
  for (const auto& t : c.triangles()) {
    const glm::vec3 e = glm::cross(all[t[1]] - all[t[0]], all[t[2]] - all[t[0]]);
    EXPECT_GT(glm::length(e), 0.0f);  // no degenerate triangle
  }
}

TEST(MouthCavity, NoSlitGivesAnEmptyCavityAndBadOptionsAreRefused) {
  TessellationOptions closed;
  closed.mouthOpening = false;
  const MaskMesh mm = *tessellateMask(referenceMask(), closed);
  Expected<MouthCavity> c = MouthCavity::create(mm);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c->empty());
  EXPECT_EQ(c->vertexCount(), 0u);
  std::vector<glm::vec3> placed(3);
  c->place(mm.mesh.positions, &placed);
  EXPECT_TRUE(placed.empty());
  const FaceFile f = faceFile(mm, mm.mesh, &*c);
  EXPECT_EQ(f.parts.size(), 1u);
  EXPECT_EQ(f.mesh.vertexCount(), mm.mesh.vertexCount());
  auto refused = [](MouthCavityOptions o, const std::string& what) {
    Expected<MouthCavity> r = MouthCavity::create(face(), o);
    ASSERT_FALSE(r.ok()) << what;
    EXPECT_THAT(r.error().message, HasSubstr(what));
  };
  MouthCavityOptions o;
  o.depth = 0.0;
  refused(o, "depth");
  o = {};
  o.roof = -0.1;
  refused(o, "roof");
  o = {};
  o.rings = 1;
  refused(o, "rings");
  o = {};
  o.backShade = std::nan("");
  refused(o, "backShade");
}

// Segments of `edgesOf`'s triangles (on `positions`) that cross a triangle of `bvh` sharing no
// vertex with them: two surfaces that meet only along a shared rim cross nowhere else exactly
// when no edge of either passes through a triangle of the other.
size_t crossings(const std::vector<std::array<uint32_t, 3>>& edgesOf,
                 const std::vector<std::array<uint32_t, 3>>& bvhTriangles,
                 const std::vector<glm::vec3>& positions, const TriangleBvh& bvh) {
  std::set<Edge> edges;
  for (const auto& t : edgesOf)
    for (int k = 0; k < 3; ++k)
      edges.insert({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  size_t n = 0;
  for (const auto& [a, b] : edges) {
    const glm::dvec3 p(positions[a]), d = glm::dvec3(positions[b]) - p;
    double from = 1e-6;
    while (std::optional<RayHit> hit = bvh.intersect(p, d, from, 1.0 - 1e-6)) {
      const auto& t = bvhTriangles[hit->triangle];
      if (std::find(t.begin(), t.end(), a) == t.end() &&
          std::find(t.begin(), t.end(), b) == t.end()) {
        ++n;
        break;
      }
      from = hit->t + 1e-9;  // a triangle beside the edge's own end: look past it
    }
  }
  return n;
}

TEST(MouthCavity, StaysBehindTheSkinUnderEveryPresetAndTheStrongestMouthActions) {
  // The pouch is placed from the lips' rigid motion and their own motion at the rim, not
  // simulated: check that what the skin does under the mouth's strongest actions never carries
  // the skin through it, nor it through the skin.
  static FaceRig rig = *FaceRig::create(referenceMask());
  const MaskMesh& mm = rig.restMesh();
  Expected<MouthCavity> c = MouthCavity::create(mm);
  ASSERT_TRUE(c.ok() && !c->empty());
  std::vector<std::pair<std::string, double>> poses;
  for (const Expression& e : rig.mask().expressions) poses.push_back({e.id, -1.0});
  for (const char* action : {"orbicularis_oris_tighten", "mentalis", "jaw_open", "jaw_clench"})
    poses.push_back({action, 2.0});
  // The pucker up to 2: without the lips' contact, past 1 the lower lip's edge row passed
  // through the upper lip's second row and carried the pouch's rim through the skin with it
  // (docs/muscles.md, "Contact between the lips").
  for (const double amplitude : {1.0, 1.5, 2.0})
    poses.push_back({"orbicularis_oris_pucker", amplitude});
  ASSERT_EQ(poses.size(), rig.mask().expressions.size() + 7);
  for (const auto& [name, amplitude] : poses) {
    rig.resetToRest();
    if (amplitude < 0.0)
      ASSERT_TRUE(rig.setExpression(name).ok()) << name << " " << amplitude;
    else {
      ASSERT_TRUE(rig.setAmplitudes(std::vector<double>(rig.amplitudes().size(), 0.0)).ok());
      ASSERT_TRUE(rig.setAmplitude(name, amplitude).ok()) << name << " " << amplitude;
    }
    rig.settle();
    std::vector<glm::vec3> all = rig.positions(), own;
    c->place(all, &own);
    all.insert(all.end(), own.begin(), own.end());
    TriMesh skin, pouch;
    skin.positions = pouch.positions = all;
    skin.triangles = mm.mesh.triangles;
    pouch.triangles = c->triangles();
    const TriangleBvh skinBvh = *TriangleBvh::build(skin), pouchBvh = *TriangleBvh::build(pouch);
    EXPECT_EQ(crossings(pouch.triangles, skin.triangles, all, skinBvh), 0u)
        << name << " " << amplitude;
    EXPECT_EQ(crossings(skin.triangles, pouch.triangles, all, pouchBvh), 0u)
        << name << " " << amplitude;
  }
}

TEST(MouthCavity, FaceFileAppendsTheCavityAfterTheSkinsVerticesInTheirOrder) {
  const MaskMesh& mm = face();
  const MouthCavity& c = cavity();
  const FaceFile strip = faceFile(mm, mm.mesh);
  EXPECT_EQ(strip.mesh.vertexCount(), mm.mesh.vertexCount());
  EXPECT_EQ(strip.mouthTriangles, mm.mouthTriangles.size());
  const FaceFile f = faceFile(mm, mm.mesh, &c);
  ASSERT_EQ(f.mesh.vertexCount(), mm.mesh.vertexCount() + c.vertexCount());
  ASSERT_EQ(f.mesh.normals.size(), f.mesh.vertexCount());
  ASSERT_EQ(f.mesh.uvs.size(), mm.mesh.uvs.empty() ? 0u : f.mesh.vertexCount());
  for (size_t i = 0; i < mm.mesh.vertexCount(); ++i) {
    ASSERT_EQ(f.mesh.positions[i], mm.mesh.positions[i]) << i;
    ASSERT_EQ(f.mesh.normals[i], mm.mesh.normals[i]) << i;
  }
  ASSERT_EQ(f.parts.size(), 2u);
  EXPECT_EQ(f.parts[0].material.name, "skin");
  EXPECT_EQ(f.parts[0].triangleCount, mm.mesh.triangleCount());
  EXPECT_EQ(f.parts[1].material.name, "mouth_interior");
  EXPECT_EQ(f.parts[1].triangleCount, c.triangles().size());
  EXPECT_TRUE(std::equal(c.triangles().begin(), c.triangles().end(),
                         f.mesh.triangles.begin() + long(mm.mesh.triangleCount())));
  EXPECT_TRUE(checkMesh(f.mesh).ok());
  EXPECT_TRUE(validateMeshParts(f.parts, f.mesh.triangleCount()).ok());
}

}  // namespace
}  // namespace mimic
