#include "spring_contact.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <unordered_map>

namespace mimic {

namespace {

using V3 = std::array<double, 3>;

inline V3 at(const std::vector<double>& p, uint32_t i) {
  return {p[3 * i], p[3 * i + 1], p[3 * i + 2]};
}
inline V3 sub(const V3& a, const V3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline double dot(const V3& a, const V3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Barycentric weights of the point of triangle (a, b, c) closest to p (Ericson, Real-Time
// Collision Detection, 5.1.5, with the weights kept).
std::array<double, 3> closestOnTriangle(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const V3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double t = d1 / (d1 - d3);
    return {1 - t, t, 0};
  }
  const V3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    return {1 - t, 0, t};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - t, t};
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) return {1, 0, 0};  // degenerate: a corner (the edges' cases caught the rest)
  return {va / sum, vb / sum, vc / sum};
}

// Parameters (s, t) of the closest points of segments p0 p1 and q0 q1 (Ericson 5.1.9); false
// where they are parallel or degenerate, whose closest points the vertex contacts find.
bool closestOnSegments(const V3& p0, const V3& p1, const V3& q0, const V3& q1, double& s,
                       double& t) {
  const V3 d1 = sub(p1, p0), d2 = sub(q1, q0), r = sub(p0, q0);
  const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r), c = dot(d1, r), b = dot(d1, d2);
  const double denom = a * e - b * b;
  if (!(a > 0 && e > 0) || !(denom > 1e-12 * a * e)) return false;
  s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
  t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return true;
}

// A uniform grid over a box, each cell listing the primitives whose box meets it (a counting
// sort: no allocation once the vectors have grown).
struct Grid {
  V3 lo{};
  double inv = 1.0;
  int n[3] = {1, 1, 1};
  std::vector<uint32_t> start, items;

  void cellRange(const V3& bl, const V3& bh, int c0[3], int c1[3]) const {
    for (int k = 0; k < 3; ++k) {
      c0[k] = std::clamp(int(std::floor((bl[k] - lo[k]) * inv)), 0, n[k] - 1);
      c1[k] = std::clamp(int(std::floor((bh[k] - lo[k]) * inv)), 0, n[k] - 1);
    }
  }
  size_t cell(int x, int y, int z) const { return (size_t(z) * n[1] + y) * n[0] + x; }

  template <typename Boxes>
  void build(const V3& boxLo, const V3& boxHi, double size, size_t count, Boxes box) {
    lo = boxLo;
    // At most 2^15 cells: a larger box (surfaces flung apart) gets larger cells.
    double cellSize = size;
    for (;;) {
      size_t total = 1;
      for (int k = 0; k < 3; ++k) {
        n[k] = std::max(1, int(std::ceil((boxHi[k] - boxLo[k]) / cellSize)));
        total *= size_t(n[k]);
      }
      if (total <= (size_t(1) << 15)) break;
      cellSize *= 2.0;
    }
    inv = 1.0 / cellSize;
    start.assign(cell(0, 0, n[2]) + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t i = 0; i < count; ++i) {
        V3 bl, bh;
        box(i, bl, bh);
        int c0[3], c1[3];
        cellRange(bl, bh, c0, c1);
        for (int z = c0[2]; z <= c1[2]; ++z)
          for (int y = c0[1]; y <= c1[1]; ++y)
            for (int x = c0[0]; x <= c1[0]; ++x) {
              const size_t c = cell(x, y, z);
              if (pass == 0)
                ++start[c + 1];
              else
                items[start[c]++] = uint32_t(i);
            }
      }
      if (pass == 0) {
        for (size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
        items.resize(start.back());
      } else {  // the fill moved each start to the next cell's: shift back
        for (size_t c = start.size() - 1; c > 0; --c) start[c] = start[c - 1];
        start[0] = 0;
      }
    }
  }
};

}  // namespace

SpringContact::SpringContact(const SpringModel& m)
    : h_(m.contactThickness), margin_(m.contactThickness) {
  assert(h_ > 0.0);
  std::unordered_map<uint32_t, uint32_t> local;
  const auto id = [&](uint32_t v) {
    auto [it, added] = local.try_emplace(v, uint32_t(global_.size()));
    if (added) global_.push_back(v);
    return it->second;
  };
  const std::vector<std::array<uint32_t, 3>>* surfaces[2] = {&m.contactFirst, &m.contactSecond};
  for (int s = 0; s < 2; ++s) {
    for (const auto& t : *surfaces[s]) tris_[s].push_back({id(t[0]), id(t[1]), id(t[2])});
    std::vector<std::array<uint32_t, 2>>& e = edges_[s];
    for (const auto& t : tris_[s])
      for (int k = 0; k < 3; ++k)
        e.push_back({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    for (const auto& t : tris_[s]) verts_[s].insert(verts_[s].end(), t.begin(), t.end());
    std::sort(verts_[s].begin(), verts_[s].end());
    verts_[s].erase(std::unique(verts_[s].begin(), verts_[s].end()), verts_[s].end());
  }
  pos_.resize(3 * global_.size());
  for (uint32_t g : global_) invMass_.push_back(1.0 / double(m.mass[g]));
}

void SpringContact::gather(const float* x, std::vector<double>& out) const {
  out.resize(3 * global_.size());
  for (size_t l = 0; l < global_.size(); ++l)
    for (int c = 0; c < 3; ++c) out[3 * l + size_t(c)] = x[4 * size_t(global_[l]) + size_t(c)];
}

double SpringContact::largestMove() const {
  double m2 = 0.0;
  for (size_t i = 0; i < pos_.size(); i += 3) {
    const double dx = pos_[i] - built_[i], dy = pos_[i + 1] - built_[i + 1],
                 dz = pos_[i + 2] - built_[i + 2];
    m2 = std::max(m2, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(m2);
}

double SpringContact::largestSpeed() const {
  double v2 = 0.0;
  for (size_t i = 0; i < vel_.size(); i += 3)
    v2 = std::max(v2, vel_[i] * vel_[i] + vel_[i + 1] * vel_[i + 1] + vel_[i + 2] * vel_[i + 2]);
  return std::sqrt(v2);
}

void SpringContact::rebuild() {
  built_ = pos_;
  valid_ = true;
  const double reach = h_ + margin_;
  V3 lo = {1e300, 1e300, 1e300}, hi = {-1e300, -1e300, -1e300};
  for (size_t i = 0; i < pos_.size(); i += 3)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], pos_[i + size_t(c)]);
      hi[c] = std::max(hi[c], pos_[i + size_t(c)]);
    }
  // Cells of twice the reach: a triangle's box grown by the reach spans a few of them.
  const double cell = 2.0 * reach;
  const auto triBox = [&](const std::array<uint32_t, 3>& t, V3& bl, V3& bh) {
    for (int c = 0; c < 3; ++c) {
      const double a = pos_[3 * t[0] + size_t(c)], b = pos_[3 * t[1] + size_t(c)],
                   d = pos_[3 * t[2] + size_t(c)];
      bl[size_t(c)] = std::min({a, b, d}) - reach;
      bh[size_t(c)] = std::max({a, b, d}) + reach;
    }
  };
  Grid grid;
  // Vertex of side s against the triangles of the other side.
  for (int s = 0; s < 2; ++s) {
    const auto& tris = tris_[1 - s];
    grid.build(lo, hi, cell, tris.size(),
               [&](size_t i, V3& bl, V3& bh) { triBox(tris[i], bl, bh); });
    vtStart_[s].assign(1, 0);
    vtTri_[s].clear();
    for (uint32_t v : verts_[s]) {
      const V3 p = at(pos_, v);
      int c0[3], c1[3];
      grid.cellRange(p, p, c0, c1);
      const size_t c = grid.cell(c0[0], c0[1], c0[2]);
      for (uint32_t k = grid.start[c]; k < grid.start[c + 1]; ++k) {
        const uint32_t t = grid.items[k];
        V3 bl, bh;
        triBox(tris[t], bl, bh);
        if (p[0] >= bl[0] && p[0] <= bh[0] && p[1] >= bl[1] && p[1] <= bh[1] && p[2] >= bl[2] &&
            p[2] <= bh[2])
          vtTri_[s].push_back(t);
      }
      vtStart_[s].push_back(uint32_t(vtTri_[s].size()));
    }
  }
  // Edges of the first side against the second's.
  const auto edgeBox = [&](const std::array<uint32_t, 2>& e, double grow, V3& bl, V3& bh) {
    for (int c = 0; c < 3; ++c) {
      const double a = pos_[3 * e[0] + size_t(c)], b = pos_[3 * e[1] + size_t(c)];
      bl[size_t(c)] = std::min(a, b) - grow;
      bh[size_t(c)] = std::max(a, b) + grow;
    }
  };
  const auto& second = edges_[1];
  grid.build(lo, hi, cell, second.size(),
             [&](size_t i, V3& bl, V3& bh) { edgeBox(second[i], reach, bl, bh); });
  ee_.clear();
  std::vector<uint32_t> seen(second.size(), ~0u);
  for (uint32_t i = 0; i < edges_[0].size(); ++i) {
    V3 bl, bh;
    edgeBox(edges_[0][i], 0.0, bl, bh);
    int c0[3], c1[3];
    grid.cellRange(bl, bh, c0, c1);
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x) {
          const size_t c = grid.cell(x, y, z);
          for (uint32_t k = grid.start[c]; k < grid.start[c + 1]; ++k) {
            const uint32_t j = grid.items[k];
            if (seen[j] == i) continue;
            seen[j] = i;
            V3 ol, oh;
            edgeBox(second[j], reach, ol, oh);
            if (bl[0] <= oh[0] && bh[0] >= ol[0] && bl[1] <= oh[1] && bh[1] >= ol[1] &&
                bl[2] <= oh[2] && bh[2] >= ol[2])
              ee_.push_back({i, j});
          }
        }
  }
}

void SpringContact::contacts(const std::vector<double>& p, double limit,
                             std::vector<Contact>& out) const {
  out.clear();
  const auto make = [&](const V3& a, const V3& b, Contact& c) {
    const V3 d = sub(a, b);
    const double len = std::sqrt(dot(d, d));
    // Exactly touching points have no direction to push along; the filter keeps them from
    // getting there.
    if (!(len < limit) || !(len > 0)) return false;
    c.distance = len;
    c.n = {d[0] / len, d[1] / len, d[2] / len};
    return true;
  };
  const auto finish = [&](Contact& c) {
    c.reach = 0.0;
    for (int i = 0; i < 4; ++i)
      c.reach += c.w[size_t(i)] * c.w[size_t(i)] * invMass_[c.v[size_t(i)]];
    if (c.reach > 0.0) out.push_back(c);
  };
  for (int s = 0; s < 2; ++s) {
    const auto& tris = tris_[1 - s];
    for (size_t i = 0; i < verts_[s].size(); ++i) {
      const uint32_t v = verts_[s][i];
      const V3 q = at(p, v);
      double best = limit * limit;
      Contact c{};
      bool found = false;
      for (uint32_t k = vtStart_[s][i]; k < vtStart_[s][i + 1]; ++k) {
        const auto& t = tris[vtTri_[s][k]];
        const V3 a = at(p, t[0]), b = at(p, t[1]), e = at(p, t[2]);
        const std::array<double, 3> w = closestOnTriangle(q, a, b, e);
        const V3 x = {w[0] * a[0] + w[1] * b[0] + w[2] * e[0],
                      w[0] * a[1] + w[1] * b[1] + w[2] * e[1],
                      w[0] * a[2] + w[1] * b[2] + w[2] * e[2]};
        const V3 d = sub(q, x);
        const double d2 = dot(d, d);
        if (d2 < best) {
          best = d2;
          c.v = {v, t[0], t[1], t[2]};
          c.w = {1.0, -w[0], -w[1], -w[2]};
          found = make(q, x, c);
        }
      }
      if (found) finish(c);
    }
  }
  for (const Pair& pr : ee_) {
    const auto& e0 = edges_[0][pr.a];
    const auto& e1 = edges_[1][pr.b];
    const V3 p0 = at(p, e0[0]), p1 = at(p, e0[1]), q0 = at(p, e1[0]), q1 = at(p, e1[1]);
    double s, t;
    if (!closestOnSegments(p0, p1, q0, q1, s, t)) continue;
    // At an end of either edge the closest points are a vertex's, which its own pair has.
    if (!(s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0)) continue;
    const V3 a = {p0[0] + s * (p1[0] - p0[0]), p0[1] + s * (p1[1] - p0[1]),
                  p0[2] + s * (p1[2] - p0[2])};
    const V3 b = {q0[0] + t * (q1[0] - q0[0]), q0[1] + t * (q1[1] - q0[1]),
                  q0[2] + t * (q1[2] - q0[2])};
    Contact c{};
    if (!make(a, b, c)) continue;
    c.v = {e0[0], e0[1], e1[0], e1[1]};
    c.w = {1 - s, s, -(1 - t), -t};
    finish(c);
  }
}

double SpringContact::normalSpeed(const Contact& c, const std::vector<double>& u) const {
  double s = 0.0;
  for (int i = 0; i < 4; ++i) {
    const size_t l = 3 * size_t(c.v[size_t(i)]);
    s += c.w[size_t(i)] * (u[l] * c.n[0] + u[l + 1] * c.n[1] + u[l + 2] * c.n[2]);
  }
  return s;
}

void SpringContact::applyImpulse(const Contact& c, double impulse, std::vector<double>& u) const {
  for (int i = 0; i < 4; ++i) {
    const uint32_t l = c.v[size_t(i)];
    const double dv = c.w[size_t(i)] * impulse * invMass_[l];
    for (int d = 0; d < 3; ++d) u[3 * size_t(l) + size_t(d)] += dv * c.n[size_t(d)];
  }
}

void SpringContact::applyFriction(const Contact& c, double limit) {
  V3 rel = {0.0, 0.0, 0.0};
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 3; ++d)
      rel[size_t(d)] += c.w[size_t(i)] * vel_[3 * size_t(c.v[size_t(i)]) + size_t(d)];
  const double un = dot(rel, c.n);
  const V3 tangential = {rel[0] - un * c.n[0], rel[1] - un * c.n[1], rel[2] - un * c.n[2]};
  const double speed = std::sqrt(dot(tangential, tangential));
  if (!(speed > 0.0)) return;
  // The impulse P = -f t / sum_i w_i^2 / m_i, v_i += w_i P / m_i, slows the pair's relative
  // tangential velocity t by the fraction f.
  const double f = std::min(1.0, limit / speed) / c.reach;
  for (int i = 0; i < 4; ++i) {
    const uint32_t l = c.v[size_t(i)];
    const double dv = c.w[size_t(i)] * f * invMass_[l];
    for (int d = 0; d < 3; ++d) vel_[3 * size_t(l) + size_t(d)] -= dv * tangential[size_t(d)];
  }
}

bool SpringContact::filter(double dt) {
  push_.assign(vel_.size(), 0.0);
  acted_.assign(contacts_.size(), 0);
  // Rounding leaves a projected pair a hair off its target: below this it counts as there.
  const double tolerance = 1e-9 * h_ / dt;
  bool any = false;
  for (int pass = 0; pass < kPasses; ++pass) {
    bool changed = false;
    for (size_t k = 0; k < contacts_.size(); ++k) {
      const Contact& c = contacts_[k];
      // The normal displacement rate this step's positions may have: down to h from beyond
      // it, apart by kPush of the overlap inside it.
      const double target =
          c.distance > h_ ? -(c.distance - h_) / dt : kPush * (h_ - c.distance) / dt;
      const double u = normalSpeed(c, vel_), q = normalSpeed(c, push_);
      if (!(u + q < target - tolerance)) continue;
      acted_[k] = 1;
      changed = true;
      // Inelastic: the approach slows to what brings the pair to h, inside h it stops.
      const double stop = c.distance > h_ ? target : 0.0;
      const double slowed = std::max(stop - u, 0.0);
      if (slowed > 0.0) {
        applyImpulse(c, slowed / c.reach, vel_);
        applyFriction(c, kFriction * slowed);
      }
      // Inside h, this step's positions move the pair apart.
      const double moved = u + slowed + q;
      if (moved < target) applyImpulse(c, (target - moved) / c.reach, push_);
    }
    any = any || changed;
    if (!changed) break;
  }
  return any;
}

int SpringContact::splits(const float* x, const float* v, float dt) {
  gather(x, pos_);
  gather(v, vel_);
  const double approach = 2.0 * largestSpeed() * double(dt);
  if (!(approach > h_)) return 1;
  if (!valid_ || margin_ - 2.0 * largestMove() < approach) {
    margin_ = std::max(h_, 2.0 * approach);
    rebuild();
  }
  contacts(pos_, h_ + approach, contacts_);
  // Only where a pair closing at its present speed would come within h in the step: where
  // none does the step is the one without contact, bit for bit.
  const bool closing = std::any_of(contacts_.begin(), contacts_.end(), [&](const Contact& c) {
    return normalSpeed(c, vel_) * double(dt) < -(c.distance - h_);
  });
  return closing ? int(std::min(std::ceil(approach / h_), 1e6)) : 1;
}

void SpringContact::beforeStep(const float* x) {
  gather(x, pos_);
}

void SpringContact::afterStep(float* x, float* v, float dt) {
  pushing_ = 0;
  gather(v, vel_);
  // Two vertices approach by at most 2 v_max dt in this step: every pair that close to h must
  // be in the list, whose pairs beyond h + margin - 2 (largest move since it was built) may be
  // missing.
  const double approach = 2.0 * largestSpeed() * double(dt);
  if (!valid_ || margin_ - 2.0 * largestMove() < approach) {
    margin_ = std::max(h_, 2.0 * approach);
    rebuild();
  }
  contacts(pos_, h_ + approach, contacts_);
  if (contacts_.empty()) return;
  before_ = vel_;
  if (!filter(double(dt))) return;
  for (uint8_t a : acted_) pushing_ += a;
  // Only the vertices the filter changed: the others keep the step's bits.
  for (size_t l = 0; l < global_.size(); ++l) {
    const size_t i = 3 * l;
    if (vel_[i] == before_[i] && vel_[i + 1] == before_[i + 1] && vel_[i + 2] == before_[i + 2] &&
        push_[i] == 0.0 && push_[i + 1] == 0.0 && push_[i + 2] == 0.0)
      continue;
    const size_t g = 4 * size_t(global_[l]);
    for (size_t d = 0; d < 3; ++d) {
      v[g + d] = float(vel_[i + d]);
      x[g + d] = float(pos_[i + d] + double(dt) * (vel_[i + d] + push_[i + d]));
    }
  }
}

}  // namespace mimic
