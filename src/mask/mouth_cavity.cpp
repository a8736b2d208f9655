#include "mimic/mask/mouth_cavity.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <Eigen/Dense>
#include <glm/geometric.hpp>

namespace mimic {

namespace {

constexpr double kPi = 3.14159265358979323846;

glm::dvec3 at(std::span<const glm::vec3> p, uint32_t v) {
  return glm::dvec3(p[v]);
}

}  // namespace

MeshMaterial skinMeshMaterial() {
  return {kSkinMaterialName, {0.80f, 0.62f, 0.54f}, 0.5f, 0.0f};
}

MeshMaterial mouthInteriorMeshMaterial() {
  return {kMouthInteriorMaterialName, {0.20f, 0.06f, 0.06f}, 0.9f, 0.0f};
}

Status MouthCavityOptions::validate() const {
  if (!(depth > 0.0 && depth <= 2.0)) return Error{"mouth cavity: depth must be in (0, 2]"};
  if (!(roof >= 0.0 && roof <= 1.0)) return Error{"mouth cavity: roof must be in [0, 1]"};
  if (rings < 2 || rings > 32) return Error{"mouth cavity: rings must be in 2..32"};
  if (!(backShade > 0.0 && backShade <= 1.0))
    return Error{"mouth cavity: backShade must be in (0, 1]"};
  return {};
}

Expected<MouthCavity> MouthCavity::create(const MaskMesh& rest, const MouthCavityOptions& o) {
  if (Status st = o.validate(); !st) return st.error();
  MouthCavity cav;
  cav.skinVertices_ = rest.mesh.vertexCount();
  if (!rest.mouth) return cav;
  const MouthSlit& slit = *rest.mouth;
  const std::vector<glm::vec3>& p = rest.mesh.positions;
  const int c0 = slit.firstColumn, c1 = slit.lastColumn, row = slit.row;
  assert(row >= 1 && row < rest.rows && c0 < c1);

  // The mouth's frame at rest: across from the right corner to the left, into the head, up.
  const glm::dvec3 right = glm::dvec3(p[rest.vertex(c0, row)]);
  const glm::dvec3 left = glm::dvec3(p[rest.vertex(c1, row)]);
  const double width = glm::length(left - right);
  if (!(width > 0.0)) return Error{"mouth cavity: the mouth corners coincide"};
  const glm::dvec3 across = (left - right) / width;
  // The face's forward direction: its vector area (the sum of its triangles' area vectors),
  // which the whole mask's front dominates, rather than the lips' own normals, which tilt
  // up and down with the lips' curve.
  glm::dvec3 forward(0.0);
  for (const auto& t : rest.mesh.triangles) {
    const glm::dvec3 a(p[t[0]]), b(p[t[1]]), c(p[t[2]]);
    forward += glm::cross(b - a, c - a);
  }
  forward -= across * glm::dot(forward, across);
  if (!(glm::length(forward) > 1e-9)) return Error{"mouth cavity: the face has no front"};
  const glm::dvec3 back = -glm::normalize(forward);
  const glm::dvec3 up = glm::normalize(glm::cross(across, back));

  const int m = o.rings, perColumn = 2 * m - 1;
  const double depth = o.depth * width, rise = o.roof * width;
  const double uMid = 0.5 * rest.uSamples.back();
  auto own = [&](int c, int j) {  // c in c0 + 1 .. c1 - 1, j in 1 .. 2m - 1
    return uint32_t(cav.skinVertices_ + size_t(c - c0 - 1) * size_t(perColumn) + size_t(j - 1));
  };
  // j in 0 .. 2m: the lower lip, own vertices, the upper lip. At a corner the profile is the
  // skin's own edge from L to U: the cavity closes on it with no vertex of its own there.
  auto profile = [&](int c, int j) {
    if (j == 0 || ((c == c0 || c == c1) && j <= m)) return rest.vertex(c, row - 1);
    if (j == 2 * m || c == c0 || c == c1) return rest.vertex(c, row);
    return own(c, j);
  };
  for (int c = c0 + 1; c < c1; ++c) {
    const uint32_t lo = rest.vertex(c, row - 1), hi = rest.vertex(c, row);
    const glm::dvec3 L(p[lo]), U(p[hi]);
    const double s = std::clamp(2.0 * glm::dot(U - right, across) / width - 1.0, -1.0, 1.0);
    const double w = std::sqrt(std::max(0.0, 1.0 - s * s));
    for (int j = 1; j < 2 * m; ++j) {
      const double theta = kPi * double(j) / double(2 * m);
      const double blend = 0.5 * (1.0 - std::cos(theta));
      const double reach = w * std::sin(theta);  // of the full depth
      const glm::dvec3 x = L + (U - L) * blend +
                           w * (depth * std::sin(theta) * back - rise * std::sin(2.0 * theta) * up);
      cav.restPositions_.push_back(glm::vec3(x));
      const glm::vec2 uv =
          rest.mesh.uvs.empty()
              ? glm::vec2(float(rest.uSamples[size_t(c)]), float(rest.vSamples[size_t(row)]))
              : glm::mix(rest.mesh.uvs[lo], rest.mesh.uvs[hi], float(blend));
      cav.uvs_.push_back(uv);
      cav.shade_.push_back(
          float(o.backShade + (1.0 - o.backShade) * (1.0 - reach) * (1.0 - reach)));
      const bool lower = 2 * j < 2 * m, seam = j == m;
      cav.lower_.push_back(seam ? 0.5f : lower ? 1.0f : 0.0f);
      cav.lip_.push_back(lower || seam ? lo : hi);
      cav.lipRest_.push_back(p[cav.lip_.back()]);
      const double fromLip = std::min(theta, kPi - theta) / (0.5 * kPi);  // 0 at a lip, 1 at seam
      cav.follow_.push_back(float((1.0 - fromLip) * (1.0 - fromLip)));
    }
  }
  // Quads between neighbouring columns, diagonals mirrored about the middle like the grid's.
  for (int c = c0; c < c1; ++c) {
    const bool leftHalf = 0.5 * (rest.uSamples[size_t(c)] + rest.uSamples[size_t(c) + 1]) < uMid;
    for (int j = 0; j < 2 * m; ++j) {
      const uint32_t a = profile(c, j), b = profile(c + 1, j);
      const uint32_t d = profile(c, j + 1), e = profile(c + 1, j + 1);
      // Beside a corner a == d for all but the middle quad: one triangle of the fan.
      auto add = [&](uint32_t x, uint32_t y, uint32_t z) {
        if (x != y && y != z && x != z) cav.triangles_.push_back({x, y, z});
      };
      if (leftHalf) {
        add(a, b, e);
        add(a, e, d);
      } else {
        add(a, b, d);
        add(b, e, d);
      }
    }
  }
  // Anchors: each lip's edge row and the two rows beyond it, between the corners.
  auto anchor = [&](Half* h, int from, int step) {
    for (int k = 0; k < 3; ++k) {
      const int r = from + step * k;
      if (r < 0 || r >= rest.rows) continue;
      for (int c = c0; c <= c1; ++c) h->anchors.push_back(rest.vertex(c, r));
    }
    for (uint32_t v : h->anchors) h->anchorRest.push_back(glm::dvec3(p[v]));
    for (const glm::dvec3& x : h->anchorRest) h->restCentroid += x;
    h->restCentroid /= double(h->anchorRest.size());
  };
  anchor(&cav.upper_, row, +1);
  anchor(&cav.lowerHalf_, row - 1, -1);
  return cav;
}

MouthCavity::Rigid MouthCavity::fit(const Half& h, std::span<const glm::vec3> skin) const {
  Rigid t;
  t.restCentroid = h.restCentroid;
  for (uint32_t v : h.anchors) t.centroid += at(skin, v);
  t.centroid /= double(h.anchors.size());
  // Kabsch: the rotation that best maps the rest anchors onto the moved ones.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < h.anchors.size(); ++i) {
    const glm::dvec3 a = h.anchorRest[i] - h.restCentroid;
    const glm::dvec3 b = at(skin, h.anchors[i]) - t.centroid;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cov(r, c) += b[r] * a[c];
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  if (!r.allFinite()) return Rigid{glm::dmat3(1.0), h.restCentroid, t.centroid};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t.rotation[j][i] = r(i, j);  // glm is column-major
  return t;
}

void MouthCavity::place(std::span<const glm::vec3> skin, std::vector<glm::vec3>* out) const {
  assert(skin.size() == skinVertices_);
  out->resize(restPositions_.size());
  if (restPositions_.empty()) return;
  const Rigid halves[2] = {fit(upper_, skin), fit(lowerHalf_, skin)};
  for (size_t i = 0; i < restPositions_.size(); ++i) {
    const glm::dvec3 x0(restPositions_[i]);
    const double lower = lower_[i];
    glm::dvec3 x = (1.0 - lower) * halves[0].apply(x0) + lower * halves[1].apply(x0);
    // Beyond the rigid motion, the lip's own: exactly the lip vertex at the rim.
    const Rigid& h = halves[lower > 0.5 ? 1 : 0];
    x += double(follow_[i]) * (at(skin, lip_[i]) - h.apply(glm::dvec3(lipRest_[i])));
    (*out)[i] = glm::vec3(x);
  }
}

std::vector<glm::vec3> MouthCavity::normals(std::span<const glm::vec3> all) const {
  assert(all.size() == skinVertices_ + restPositions_.size());
  std::vector<glm::dvec3> sum(restPositions_.size(), glm::dvec3(0.0));
  for (const auto& t : triangles_) {
    const glm::dvec3 a = at(all, t[0]), b = at(all, t[1]), c = at(all, t[2]);
    const glm::dvec3 n = glm::cross(b - a, c - a);  // twice the area, along the normal
    for (uint32_t v : t)
      if (v >= skinVertices_) sum[v - skinVertices_] += n;
  }
  std::vector<glm::vec3> out(sum.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    const double l = glm::length(sum[i]);
    out[i] = l > 0.0 && std::isfinite(l) ? glm::vec3(sum[i] / l) : glm::vec3(0, 0, 1);
  }
  return out;
}

FaceFile faceFile(const MaskMesh& rest, const TriMesh& skin, const MouthCavity* cavity) {
  assert(skin.positions.size() == rest.mesh.positions.size());
  FaceFile f;
  f.mesh.positions = skin.positions;
  f.mesh.normals = skin.normals;
  f.mesh.uvs = skin.uvs;
  f.mesh.triangles = rest.mesh.triangles;
  f.parts.push_back({rest.mesh.triangles.size(), skinMeshMaterial()});
  const bool withCavity = cavity && !cavity->empty();
  assert(!withCavity || cavity->skinVertexCount() == skin.positions.size());
  const std::vector<std::array<uint32_t, 3>>& mouth =
      withCavity ? cavity->triangles() : rest.mouthTriangles;
  if (withCavity) {
    std::vector<glm::vec3> own;
    cavity->place(skin.positions, &own);
    f.mesh.positions.insert(f.mesh.positions.end(), own.begin(), own.end());
    if (!skin.normals.empty()) {
      const std::vector<glm::vec3> n = cavity->normals(f.mesh.positions);
      f.mesh.normals.insert(f.mesh.normals.end(), n.begin(), n.end());
    }
    if (!skin.uvs.empty())
      f.mesh.uvs.insert(f.mesh.uvs.end(), cavity->uvs().begin(), cavity->uvs().end());
  }
  f.mouthTriangles = mouth.size();
  if (f.mouthTriangles) {
    f.mesh.triangles.insert(f.mesh.triangles.end(), mouth.begin(), mouth.end());
    f.parts.push_back({f.mouthTriangles, mouthInteriorMeshMaterial()});
  }
  return f;
}

}  // namespace mimic
