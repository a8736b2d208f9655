#include "mimic/sim/spring_solver.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <numeric>
#include <thread>

#include <glm/geometric.hpp>

#include "spring_contact.h"
#include "spring_hinges.h"
#include "spring_sweep.h"

namespace mimic {

namespace {

using sweep::kChunk;
using sweep::kGroup;
using sweep::kMaxFused;

bool finitePositive(float x) {
  return std::isfinite(x) && x > 0.0f;
}

// One function for the spring length, so rest lengths and step lengths round identically and
// a mesh at rest feels exactly zero force.
inline float length3(float dx, float dy, float dz) {
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Undirected edges bucketed by their smaller vertex (a counting sort: O(N) for meshes of
// bounded degree), each with the vertices opposite it in its (at most two) triangles.
struct EdgeTable {
  std::vector<uint32_t> start;  // CSR offsets by smaller vertex
  std::vector<uint32_t> other;  // larger vertex
  std::vector<uint32_t> opp0, opp1;
  std::vector<uint8_t> uses;
};

constexpr uint32_t kNone = 0xffffffffu;

EdgeTable buildEdges(size_t nv, const std::vector<std::array<uint32_t, 3>>& tris) {
  EdgeTable t;
  t.start.assign(nv + 1, 0);
  for (const auto& f : tris)
    for (int k = 0; k < 3; ++k) ++t.start[std::min(f[k], f[(k + 1) % 3]) + 1];
  for (size_t i = 0; i < nv; ++i) t.start[i + 1] += t.start[i];
  const size_t slots = t.start[nv];
  t.other.assign(slots, kNone);
  t.opp0.assign(slots, kNone);
  t.opp1.assign(slots, kNone);
  t.uses.assign(slots, 0);
  for (const auto& f : tris) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = std::min(f[k], f[(k + 1) % 3]), b = std::max(f[k], f[(k + 1) % 3]);
      const uint32_t opposite = f[(k + 2) % 3];
      // Find b in a's bucket (buckets are as short as a vertex's degree) or take a free slot.
      for (uint32_t s = t.start[a]; s < t.start[a + 1]; ++s) {
        if (t.other[s] == b || t.other[s] == kNone) {
          t.other[s] = b;
          (t.uses[s] == 0 ? t.opp0[s] : t.opp1[s]) = opposite;
          t.uses[s] = uint8_t(std::min(255, t.uses[s] + 1));
          break;
        }
      }
    }
  }
  return t;
}

// Breadth-first order from vertex 0 (and each further component): neighbouring vertices get
// nearby indices whatever order the file had, which keeps the spring loop in cache.
std::vector<uint32_t> breadthFirstOrder(size_t nv, const EdgeTable& e) {
  std::vector<uint32_t> degree(nv + 1, 0);
  for (size_t a = 0; a < nv; ++a)
    for (uint32_t s = e.start[a]; s < e.start[a + 1]; ++s)
      if (e.other[s] != kNone) {
        ++degree[a + 1];
        ++degree[e.other[s] + 1];
      }
  for (size_t i = 0; i < nv; ++i) degree[i + 1] += degree[i];
  std::vector<uint32_t> adj(degree[nv]), fill(degree.begin(), degree.end() - 1);
  for (size_t a = 0; a < nv; ++a)
    for (uint32_t s = e.start[a]; s < e.start[a + 1]; ++s)
      if (uint32_t b = e.other[s]; b != kNone) {
        adj[fill[a]++] = b;
        adj[fill[b]++] = uint32_t(a);
      }
  std::vector<uint32_t> order;
  order.reserve(nv);
  std::vector<uint8_t> seen(nv, 0);
  for (size_t root = 0; root < nv; ++root) {
    if (seen[root]) continue;
    seen[root] = 1;
    size_t head = order.size();
    order.push_back(uint32_t(root));
    while (head < order.size()) {
      const uint32_t v = order[head++];
      for (uint32_t k = degree[v]; k < degree[v + 1]; ++k)
        if (!seen[adj[k]]) {
          seen[adj[k]] = 1;
          order.push_back(adj[k]);
        }
    }
  }
  return order;
}

bool cpuHas(SimdKernel kernel) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  if (kernel == SimdKernel::kAvx2) return __builtin_cpu_supports("avx2");
  if (kernel == SimdKernel::kAvx512) return __builtin_cpu_supports("avx512f");
#endif
  return kernel == SimdKernel::kPortable || kernel == SimdKernel::kAuto;
}

sweep::Kernel builtKernel(SimdKernel kernel) {
  switch (kernel) {
    case SimdKernel::kAvx2:
      return sweep::avx2Kernel();
    case SimdKernel::kAvx512:
      return sweep::avx512Kernel();
    default:
      return sweep::portableKernel();
  }
}

// The kernel that runs: the one asked for, or the widest this build and CPU have.
SimdKernel resolve(SimdKernel kernel) {
  if (kernel != SimdKernel::kAuto) return kernel;
  for (SimdKernel k : {SimdKernel::kAvx512, SimdKernel::kAvx2})
    if (simdKernelSupported(k)) return k;
  return SimdKernel::kPortable;
}

// The hinges of options.hingeEdges, in the model's vertex order, with their rest angles.
template <typename Scale>
Status addHinges(const TriMesh& mesh, const SpringModelOptions& o, const Scale& scale,
                 SpringModel& m) {
  if (o.hingeEdges.empty()) return {};
  Expected<std::vector<std::array<uint32_t, 4>>> wings = hinges::orientHinges(mesh, o.hingeEdges);
  if (!wings) return wings.error();
  const auto at = [&](uint32_t v) { return &mesh.positions[v].x; };
  for (size_t i = 0; i < wings->size(); ++i) {
    const std::array<uint32_t, 4>& h = (*wings)[i];
    const std::array<float, 2> areas = hinges::wingAreas2(at(h[0]), at(h[1]), at(h[2]), at(h[3]));
    // A wing flat at rest has no fold angle, and its fade (a tenth of its |n|^2) would be 0:
    // 1/fade then divides by zero. Refused below a height of 1e-6 of the hinge edge.
    const glm::vec3 e = mesh.positions[h[1]] - mesh.positions[h[0]];
    const float e4 = glm::dot(e, e) * glm::dot(e, e);
    for (int k = 0; k < 2; ++k)
      if (!(areas[k] > 1e-12f * e4) || !std::isfinite(areas[k]))
        return Error{"hinge edge (" + std::to_string(h[0]) + ", " + std::to_string(h[1]) +
                     "): its triangle with vertex " + std::to_string(h[2 + k]) +
                     " has no area at rest, so the fold has no angle"};
    m.hinges.push_back({m.inverse[h[0]], m.inverse[h[1]], m.inverse[h[2]], m.inverse[h[3]]});
    const float own = o.hingeScale.empty() ? 1.0f : o.hingeScale[i];
    m.hingeStiffness.push_back(o.hingeStiffness * own * 0.5f * (scale(h[0]) + scale(h[1])));
    m.hingeRestAngle.push_back(hinges::dihedralAngle(at(h[0]), at(h[1]), at(h[2]), at(h[3])));
    m.hingeFade.push_back(hinges::kFadeFraction * areas[0]);
    m.hingeFade.push_back(hinges::kFadeFraction * areas[1]);
  }
  return {};
}

// The hinges' part of each node's stiffness bound at rest (hinges::addRowSums), added to `out`.
void hingeRowSums(const SpringModel& m, std::vector<double>& out) {
  std::vector<float> x(4 * m.vertexCount(), 0.0f);
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    x[4 * i] = m.restX[i];
    x[4 * i + 1] = m.restY[i];
    x[4 * i + 2] = m.restZ[i];
  }
  std::vector<uint32_t> ends;
  for (const std::array<uint32_t, 4>& h : m.hinges)
    for (uint32_t v : h) ends.push_back(4 * v);
  const hinges::HingeView view{ends.data(), m.hingeStiffness.data(), m.hingeRestAngle.data(),
                               m.hingeFade.data(), m.hingeCount()};
  hinges::addRowSums(view, x.data(), out);
}

}  // namespace

// Steps spread over threads: thread k runs steps k, k + T, k + 2T, ... of a job, each step
// following the one before (on another thread) chunk by chunk under the same rule as
// sweepSteps(): a chunk waits until the previous step has integrated every vertex it touches.
// Each thread publishes its current step's progress in its own slot (step number and vertices
// done, one 64-bit counter, release); a waiter acquires it, so what the previous step wrote is
// visible, and the previous step has finished reading what this one is about to overwrite (it
// never reads a vertex again once it has integrated it). The bits are those of one thread.
class SpringSolver::StepThreads {
 public:
  explicit StepThreads(int threads) : slots_(size_t(threads)) {
    for (int k = 1; k < threads; ++k) workers_.emplace_back([this, k] { workerLoop(k); });
  }
  ~StepThreads() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  int threads() const { return int(slots_.size()); }

  void run(sweep::ChunkFunction chunk, const sweep::Sweep& w, int steps) {
    assert(steps >= 1);
    for (Slot& s : slots_) s.progress.store(0, std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      chunk_ = chunk;
      sweep_ = w;
      steps_ = steps;
      pending_ = int(workers_.size());
      ++generation_;
    }
    wake_.notify_all();
    runSteps(0);
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [this] { return pending_ == 0; });
  }

 private:
  struct alignas(64) Slot {
    std::atomic<uint64_t> progress{0};  // step t (from 1) at `done` vertices: t (n + 1) + done
  };

  void workerLoop(int k) {
    uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return quit_ || generation_ != seen; });
        if (quit_) return;
        seen = generation_;
      }
      runSteps(k);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --pending_;
      }
      finished_.notify_one();
    }
  }

  void runSteps(int k) {
    const sweep::Sweep& w = sweep_;
    const uint64_t stride = uint64_t(w.vertices) + 1;
    const int T = threads();
    for (int t = 1 + k; t <= steps_; t += T) {
      sweep::Cursor c = sweep::Cursor::start(w);
      Slot& mine = slots_[size_t(k)];
      const Slot& previous = slots_[size_t((t - 2 + T) % T)];
      while (!c.finished()) {
        if (t > 1) {
          const size_t chunk = c.s / sweep::kChunk;
          uint64_t vertices = std::min<uint64_t>(uint64_t(w.reach[chunk]) + 1, w.vertices);
          if (w.pass && chunk == w.passChunk) vertices = std::max<uint64_t>(vertices, w.passNeeds);
          const uint64_t need = uint64_t(t - 1) * stride + vertices;
          for (int spin = 0; previous.progress.load(std::memory_order_acquire) < need; ++spin)
            if (spin > 64) std::this_thread::yield();
        }
        chunk_(w, c);
        mine.progress.store(uint64_t(t) * stride + c.done, std::memory_order_release);
      }
    }
  }

  std::vector<Slot> slots_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  bool quit_ = false;
  uint64_t generation_ = 0;
  int pending_ = 0;
  sweep::ChunkFunction chunk_ = nullptr;
  sweep::Sweep sweep_{};
  int steps_ = 0;
};

const char* simdKernelName(SimdKernel kernel) {
  switch (kernel) {
    case SimdKernel::kAuto:
      return "auto";
    case SimdKernel::kPortable:
      return "portable";
    case SimdKernel::kAvx2:
      return "avx2";
    case SimdKernel::kAvx512:
      return "avx512";
  }
  return "?";
}

bool simdKernelSupported(SimdKernel kernel) {
  return bool(builtKernel(kernel)) && cpuHas(kernel);
}

namespace {

// A per-vertex scale of the model: empty, or one value in [0, 1000] per vertex.
Status checkVertexScale(const std::vector<float>& scale, size_t vertexCount, const char* what) {
  if (!scale.empty() && scale.size() != vertexCount)
    return Error{std::string(what) + " scale has " + std::to_string(scale.size()) + " values for " +
                 std::to_string(vertexCount) + " vertices"};
  for (float s : scale)
    if (!std::isfinite(s) || s < 0 || s > 1e3f)
      return Error{std::string(what) + " scales must be in [0, 1000]"};
  return {};
}

}  // namespace

Status SpringModelOptions::validate(size_t vertexCount) const {
  if (!std::isfinite(edgeStiffness) || edgeStiffness < 0 || edgeStiffness > 1e9f)
    return Error{"edge stiffness must be in [0, 1e9]"};
  if (!std::isfinite(bendStiffness) || bendStiffness < 0 || bendStiffness > 1e9f)
    return Error{"bending stiffness must be in [0, 1e9]"};
  if (!finitePositive(vertexMass) || vertexMass < 1e-6f || vertexMass > 1e6f)
    return Error{"vertex mass must be in [1e-6, 1e6] g"};
  if (Status st = checkVertexScale(stiffnessScale, vertexCount, "stiffness"); !st) return st;
  if (Status st = checkVertexScale(restScale, vertexCount, "rest feedback"); !st) return st;
  for (const auto* surface : {&contactFirst, &contactSecond})
    for (const auto& t : *surface)
      for (uint32_t v : t)
        if (v >= vertexCount)
          return Error{"contact surface triangle indexes vertex " + std::to_string(v) + " of " +
                       std::to_string(vertexCount)};
  if (!std::isfinite(contactThickness) || contactThickness <= 0 || contactThickness > 1e3f)
    return Error{"contact thickness must be in (0, 1000] mm"};
  if (!std::isfinite(hingeStiffness) || hingeStiffness < 0 || hingeStiffness > 1e9f)
    return Error{"hinge stiffness must be in [0, 1e9]"};
  if (!hingeScale.empty() && hingeScale.size() != hingeEdges.size())
    return Error{"hinge scale has " + std::to_string(hingeScale.size()) + " values for " +
                 std::to_string(hingeEdges.size()) + " hinge edges"};
  for (const float s : hingeScale)
    if (!(s >= 0.0f && s <= 1000.0f)) return Error{"hinge scale must be in [0, 1000]"};
  return {};
}

namespace {

// The contact pass runs where both surfaces exist.
bool hasContact(const SpringModel& m) {
  return !m.contactFirst.empty() && !m.contactSecond.empty();
}

}  // namespace

Expected<SpringModel> buildSpringModel(const TriMesh& mesh, const SpringModelOptions& o) {
  MeshCheckOptions check;
  check.requireManifold = false;
  if (Status st = checkMesh(mesh, check); !st) return st.error();
  if (Status st = o.validate(mesh.vertexCount()); !st) return st.error();
  const size_t nv = mesh.vertexCount();
  const EdgeTable edges = buildEdges(nv, mesh.triangles);

  SpringModel m;
  m.order = breadthFirstOrder(nv, edges);
  m.inverse.resize(nv);
  for (size_t i = 0; i < nv; ++i) m.inverse[m.order[i]] = uint32_t(i);
  m.restX.resize(nv);
  m.restY.resize(nv);
  m.restZ.resize(nv);
  for (size_t i = 0; i < nv; ++i) {
    const glm::vec3& p = mesh.positions[m.order[i]];
    m.restX[i] = p.x;
    m.restY[i] = p.y;
    m.restZ[i] = p.z;
  }
  m.mass.assign(nv, o.vertexMass);
  m.restScale.assign(nv, 1.0f);
  if (!o.restScale.empty())
    for (size_t i = 0; i < nv; ++i) m.restScale[i] = o.restScale[m.order[i]];
  const std::vector<glm::vec3> normals = mesh.normals.size() == nv
                                             ? mesh.normals
                                             : computeVertexNormals(mesh.positions, mesh.triangles);
  m.normal.resize(3 * nv);
  for (size_t i = 0; i < nv; ++i) {
    const glm::vec3& n = normals[m.order[i]];
    const float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    const float inv = len > 0.0f && std::isfinite(len) ? 1.0f / len : 0.0f;
    for (int c = 0; c < 3; ++c) m.normal[3 * i + size_t(c)] = n[c] * inv;
  }

  const auto scale = [&](uint32_t meshVertex) {
    return o.stiffnessScale.empty() ? 1.0f : o.stiffnessScale[meshVertex];
  };
  struct Raw {
    uint32_t a, b;
    float k, base;  // scaled stiffness, and what it would be without the scale
  };
  std::vector<Raw> raw;
  raw.reserve(edges.other.size() * 2);
  const auto add = [&](uint32_t u, uint32_t v, float k) {
    const float kk = k * 0.5f * (scale(u) + scale(v));
    uint32_t a = m.inverse[u], b = m.inverse[v];
    if (a > b) std::swap(a, b);
    raw.push_back({a, b, kk, k});
  };
  for (size_t a = 0; a < nv; ++a) {
    for (uint32_t s = edges.start[a]; s < edges.start[a + 1]; ++s) {
      if (edges.other[s] == kNone) continue;
      add(uint32_t(a), edges.other[s], o.edgeStiffness);
      if (edges.uses[s] == 2 && edges.opp0[s] != edges.opp1[s])
        add(edges.opp0[s], edges.opp1[s], o.bendStiffness);
    }
  }
  if (Status st = addHinges(mesh, o, scale, m); !st) return st.error();
  // Mass scaling: a node whose springs are stiffer than the uniform skin's gets that much more
  // mass, so its natural frequency (and the global stable step, set by the stiffest node)
  // stays that of the uniform skin. Equilibria do not depend on the masses.
  if (o.scaleMassWithStiffness && !o.stiffnessScale.empty()) {
    std::vector<double> scaled(nv, 0.0), base(nv, 0.0);
    for (const Raw& r : raw) {
      scaled[r.a] += r.k;
      scaled[r.b] += r.k;
      base[r.a] += r.base;
      base[r.b] += r.base;
    }
    for (size_t i = 0; i < nv; ++i)
      if (base[i] > 0.0 && scaled[i] > base[i])
        m.mass[i] = float(o.vertexMass * scaled[i] / base[i]);
  }
  for (const auto& [from, to] :
       {std::pair{&o.contactFirst, &m.contactFirst}, std::pair{&o.contactSecond, &m.contactSecond}})
    for (const auto& t : *from) to->push_back({m.inverse[t[0]], m.inverse[t[1]], m.inverse[t[2]]});
  m.contactThickness = o.contactThickness;
  // Likewise the hinges' nodes: where the hinges would raise a node's bound above the stiffest
  // node's, it gets the mass that keeps it there, so they do not shrink the global step.
  if (o.scaleMassWithStiffness && !m.hinges.empty()) {
    std::vector<double> bound(nv, 0.0), hinge(nv, 0.0);
    for (const Raw& r : raw) {
      bound[r.a] += 2.0 * r.k;
      bound[r.b] += 2.0 * r.k;
    }
    double stiffest = 0.0;
    for (size_t i = 0; i < nv; ++i) stiffest = std::max(stiffest, bound[i] / m.mass[i]);
    hingeRowSums(m, hinge);
    for (size_t i = 0; i < nv; ++i)
      if (hinge[i] > 0.0 && stiffest > 0.0)
        m.mass[i] = std::max(m.mass[i], float((bound[i] + hinge[i]) / stiffest));
  }
  // Counting sort by the first endpoint so the spring loop walks memory forward.
  std::vector<uint32_t> count(nv + 1, 0);
  for (const Raw& r : raw) ++count[r.a + 1];
  for (size_t i = 0; i < nv; ++i) count[i + 1] += count[i];
  const size_t ns = raw.size();
  m.springA.resize(ns);
  m.springB.resize(ns);
  m.stiffness.resize(ns);
  m.restLength.resize(ns);
  for (const Raw& r : raw) {
    const uint32_t s = count[r.a]++;
    m.springA[s] = r.a;
    m.springB[s] = r.b;
    m.stiffness[s] = r.k;
    m.restLength[s] = length3(m.restX[r.b] - m.restX[r.a], m.restY[r.b] - m.restY[r.a],
                              m.restZ[r.b] - m.restZ[r.a]);
  }
  return m;
}

Status SpringSolverOptions::validate() const {
  if (!std::isfinite(damping) || damping < 0 || damping > 1e9f)
    return Error{"damping must be in [0, 1e9]"};
  if (!std::isfinite(restStiffness) || restStiffness < 0 || restStiffness > 1e9f)
    return Error{"rest stiffness must be in [0, 1e9]"};
  if (!std::isfinite(restNormalStiffness) || restNormalStiffness < 0 || restNormalStiffness > 1e9f)
    return Error{"rest normal stiffness must be in [0, 1e9]"};
  if (!std::isfinite(safety) || safety <= 0 || safety > 1) return Error{"safety must be in (0, 1]"};
  if (maxSubsteps < 1 || maxSubsteps > 10000000) return Error{"max substeps must be in [1, 1e7]"};
  if (threads < 1 || threads > 8) return Error{"solver threads must be in [1, 8]"};
  if (!simdKernelSupported(kernel))
    return Error{std::string("the ") + simdKernelName(kernel) +
                 " spring kernel is not available on this CPU or build"};
  return {};
}

SpringSolver::SpringSolver(SpringModel model, const SpringSolverOptions& options)
    : model_(std::move(model)), options_(options) {
  assert(options_.validate().ok());
  const size_t n = model_.vertexCount();
  assert(n <= kMaxSolverVertices);  // the kernels address vertices by 32-bit float offsets
  assert(model_.restScale.empty() || model_.restScale.size() == n);
  rest_.assign(4 * n, 0.0f);
  normal_.assign(4 * n, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    rest_[4 * i] = model_.restX[i];
    rest_[4 * i + 1] = model_.restY[i];
    rest_[4 * i + 2] = model_.restZ[i];
    if (model_.normal.size() == 3 * n)
      for (int c = 0; c < 3; ++c) normal_[4 * i + size_t(c)] = model_.normal[3 * i + size_t(c)];
    rest_[4 * i + 3] = restStiffness(i);
    normal_[4 * i + 3] = restNormalStiffness(i);
  }
  for (auto* v : {&pos_, &vel_, &force_, &external_}) v->assign(4 * n, 0.0f);
  resetToRest();
  invMass_.resize(n);
  for (size_t i = 0; i < n; ++i) invMass_[i] = 1.0f / model_.mass[i];
  kernel_ = resolve(options_.kernel);
  const sweep::Kernel built = builtKernel(kernel_);
  steps_ = built.steps;
  chunk_ = built.chunk;
  buildSweep();
  computeStableStep();
  if (hasContact(model_)) contact_.pass = std::make_unique<SpringContact>(model_);
}

void SpringSolver::buildSweep() {
  // The sweep needs every spring as (smaller, larger) end, sorted by the smaller end (a stable
  // counting sort keeps the model's order among a vertex's springs), and padded to whole groups.
  const size_t n = model_.vertexCount(), ns = model_.springCount();
  std::vector<uint32_t> count(n + 1, 0);
  for (size_t s = 0; s < ns; ++s) ++count[std::min(model_.springA[s], model_.springB[s]) + 1];
  for (size_t i = 0; i < n; ++i) count[i + 1] += count[i];
  const size_t padded = (ns + kGroup - 1) / kGroup * kGroup;
  const uint32_t last = n > 0 ? uint32_t(n - 1) : 0;
  sweepA_.assign(padded, last);  // padding: a zero-length spring of stiffness 0 on the last
  sweepB_.assign(padded, last);  // vertex, which adds exactly zero
  sweepK_.assign(padded, 0.0f);
  sweepL_.assign(padded, 0.0f);
  for (size_t s = 0; s < ns; ++s) {
    const uint32_t a = model_.springA[s], b = model_.springB[s];
    const uint32_t t = count[std::min(a, b)]++;
    sweepA_[t] = std::min(a, b);
    sweepB_[t] = std::max(a, b);
    sweepK_[t] = model_.stiffness[s];
    sweepL_[t] = model_.restLength[s];
  }
  // Per chunk, the highest vertex its springs (and every earlier chunk's) touch, and the
  // vertex its integration stops at (at most the next chunk's first smaller end); the last chunk
  // integrates everything.
  const size_t chunks = (padded + kChunk - 1) / kChunk;
  sweepReach_.assign(chunks, 0);
  uint32_t reach = 0;
  for (size_t c = 0; c < chunks; ++c) {
    const size_t end = std::min(padded, (c + 1) * kChunk);
    for (size_t s = c * kChunk; s < end; ++s) reach = std::max(reach, sweepB_[s]);
    sweepReach_[c] = end < padded ? std::max(reach, sweepA_[end]) : uint32_t(n);
  }
  // The kernels take the ends as float offsets (see sweep::Sweep::a).
  for (auto* ends : {&sweepA_, &sweepB_})
    for (uint32_t& e : *ends) e *= 4;
  // The hinges' pass runs before the first chunk that reaches one of their vertices, once the
  // step before has integrated all of them (see sweep::Sweep::pass).
  hingeEnds_.clear();
  uint32_t lowest = ~0u, highest = 0;
  for (const std::array<uint32_t, 4>& h : model_.hinges)
    for (uint32_t v : h) {
      hingeEnds_.push_back(4 * v);
      lowest = std::min(lowest, v);
      highest = std::max(highest, v);
    }
  hingeChunk_ = 0;
  while (hingeChunk_ + 1 < chunks && sweepReach_[hingeChunk_] < lowest) ++hingeChunk_;
  hingeNeeds_ = model_.hinges.empty() ? 0 : size_t(highest) + 1;
}

hinges::HingeView SpringSolver::hingeView() const {
  return {hingeEnds_.data(), model_.hingeStiffness.data(), model_.hingeRestAngle.data(),
          model_.hingeFade.data(), model_.hingeCount()};
}

Expected<SpringSolver> SpringSolver::create(SpringModel model, const SpringSolverOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  if (model.vertexCount() > kMaxSolverVertices)
    return Error{"spring model has " + std::to_string(model.vertexCount()) +
                 " vertices; the solver takes at most " + std::to_string(kMaxSolverVertices)};
  if (!model.restScale.empty() && model.restScale.size() != model.vertexCount())
    return Error{"spring model has " + std::to_string(model.restScale.size()) +
                 " rest feedback scales for " + std::to_string(model.vertexCount()) + " vertices"};
  return SpringSolver(std::move(model), options);
}

void SpringSolver::computeStableStep() {
  // Gershgorin: every eigenvalue of M^-1 K is at most max_i (2 sum_j k_ij + k_r,i + k_n,i) / m_i.
  // The hinges add their own row sums, at rest (their second-derivative term, k (theta -
  // theta0) d2theta/dx2, is zero there).
  std::vector<double> ksum(model_.vertexCount(), 0.0), hinge(model_.vertexCount(), 0.0);
  for (size_t s = 0; s < model_.springCount(); ++s) {
    ksum[model_.springA[s]] += model_.stiffness[s];
    ksum[model_.springB[s]] += model_.stiffness[s];
  }
  hingeRowSums(model_, hinge);
  double lambda = 0.0;
  for (size_t i = 0; i < ksum.size(); ++i)
    lambda =
        std::max(lambda, (2.0 * ksum[i] + hinge[i] + restStiffness(i) + restNormalStiffness(i)) /
                             model_.mass[i]);
  stableDt_ = lambda > 0.0 ? float(options_.safety * 2.0 / std::sqrt(lambda)) : 1.0f;
}

Status SpringSolver::setExternalForces(const std::vector<glm::vec3>& forces) {
  const size_t n = model_.vertexCount();
  if (forces.empty()) {
    std::fill(external_.begin(), external_.end(), 0.0f);
    return {};
  }
  if (forces.size() != n)
    return Error{"external forces have " + std::to_string(forces.size()) + " entries for " +
                 std::to_string(n) + " vertices"};
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3& f = forces[model_.order[i]];
    if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z))
      return Error{"external force on vertex " + std::to_string(model_.order[i]) +
                   " is not finite"};
  }
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3& f = forces[model_.order[i]];
    external_[4 * i] = f.x;
    external_[4 * i + 1] = f.y;
    external_[4 * i + 2] = f.z;
  }
  return {};
}

void SpringSolver::step(float dt) {
  step(dt, 1);
}

void SpringSolver::step(float dt, int count) {
  assert(count >= 0);
  const size_t n = model_.vertexCount();
  if (n == 0 || count <= 0) return;
  // exp() per vertex per substep would cost as much as the springs: cache it per dt.
  if (dt != decayDt_) {
    decay_.resize(n);
    dtInvMass_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      decay_[i] = std::exp(-options_.damping * dt * invMass_[i]);
      dtInvMass_[i] = dt * invMass_[i];
    }
    decayDt_ = dt;
  }
  sweep::Sweep w;
  w.x = pos_.data();
  w.v = vel_.data();
  w.f = force_.data();
  w.ext = external_.data();
  w.rest = rest_.data();
  w.normal = normal_.data();
  w.decay = decay_.data();
  w.dtInvMass = dtInvMass_.data();
  w.a = sweepA_.data();
  w.b = sweepB_.data();
  w.k = sweepK_.data();
  w.len0 = sweepL_.data();
  w.reach = sweepReach_.data();
  w.vertices = n;
  w.springs = sweepA_.size();
  w.dt = dt;
  const hinges::HingeView hingeView = this->hingeView();
  if (hingeView.count > 0) {
    w.pass = hinges::sweepPass;
    w.passData = &hingeView;
    w.passChunk = hingeChunk_;
    w.passNeeds = hingeNeeds_;
  }
  if (contact_.pass) {
    // The contact filter corrects each step's velocities before the next step reads them, so
    // no two steps share a pass; the hinges' pass still runs inside each step.
    for (int t = 0; t < count; ++t) {
      contact_.pass->beforeStep(pos_.data());
      steps_(w, 1);
      contact_.pass->afterStep(pos_.data(), vel_.data(), dt);
    }
    return;
  }
  if (options_.threads > 1 && count > 1) {
    if (!threads_.pool) threads_.pool.reset(new StepThreads(options_.threads));
    threads_.pool->run(chunk_, w, count);
    return;
  }
  for (int done = 0; done < count; done += kMaxFused) steps_(w, std::min(kMaxFused, count - done));
}

StepSummary SpringSolver::advance(float frameTime) {
  StepSummary summary;
  if (!(frameTime > 0.0f) || !std::isfinite(frameTime)) return summary;
  const double wanted = std::ceil(double(frameTime) / double(stableDt_));
  int steps = int(std::min<double>(wanted, options_.maxSubsteps));
  summary.clamped = wanted > options_.maxSubsteps;
  summary.substep = summary.clamped ? stableDt_ : frameTime / float(steps);
  if (!contact_.pass) {
    step(summary.substep, steps);
    summary.substeps = steps;
  } else {
    // A substep in which the contact surfaces, close, could close by more than their thickness
    // runs as several shorter ones (SpringContact::splits), within maxSubsteps in all.
    for (int t = 0; t < steps; ++t) {
      const int left = options_.maxSubsteps - summary.substeps - (steps - t - 1);
      const int parts = std::clamp(contact_.pass->splits(pos_.data(), vel_.data(), summary.substep),
                                   1, std::max(1, left));
      step(parts == 1 ? summary.substep : summary.substep / float(parts), parts);
      summary.substeps += parts;
    }
  }
  summary.kineticEnergy = kineticEnergy();
  return summary;
}

void SpringSolver::resetToRest() {
  // rest_'s fourth float is the feedback's stiffness; a position's stays 0.
  for (size_t i = 0; i < pos_.size(); ++i) pos_[i] = i % 4 == 3 ? 0.0f : rest_[i];
  std::fill(vel_.begin(), vel_.end(), 0.0f);
}

float SpringSolver::restStiffness(size_t i) const {
  return model_.restScale.empty() ? options_.restStiffness
                                  : options_.restStiffness * model_.restScale[i];
}

float SpringSolver::restNormalStiffness(size_t i) const {
  return model_.restScale.empty() ? options_.restNormalStiffness
                                  : options_.restNormalStiffness * model_.restScale[i];
}

SpringState SpringSolver::state() const {
  // x, y, z per vertex (the kernel's fourth lane is always 0 and stays inside).
  const size_t n = model_.vertexCount();
  SpringState s;
  s.position.resize(3 * n);
  s.velocity.resize(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 3; ++c) {
      s.position[3 * i + c] = pos_[4 * i + c];
      s.velocity[3 * i + c] = vel_[4 * i + c];
    }
  return s;
}

Status SpringSolver::setState(const SpringState& state) {
  const size_t n = model_.vertexCount();
  if (state.position.size() != 3 * n || state.velocity.size() != 3 * n)
    return Error{"solver state of " + std::to_string(state.position.size() / 3) +
                 " vertices for a model of " + std::to_string(n)};
  const auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  if (!finite(state.position) || !finite(state.velocity))
    return Error{"solver state has non-finite values"};
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 3; ++c) {
      pos_[4 * i + c] = state.position[3 * i + c];
      vel_[4 * i + c] = state.velocity[3 * i + c];
    }
  return {};
}

std::vector<glm::vec3> SpringSolver::positions() const {
  std::vector<glm::vec3> out(model_.vertexCount());
  for (size_t i = 0; i < out.size(); ++i)
    out[model_.order[i]] = {pos_[4 * i], pos_[4 * i + 1], pos_[4 * i + 2]};
  return out;
}

Status SpringSolver::setPositions(const std::vector<glm::vec3>& p) {
  if (p.size() != model_.vertexCount())
    return Error{"got " + std::to_string(p.size()) + " positions for " +
                 std::to_string(model_.vertexCount()) + " vertices"};
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::vec3& q = p[model_.order[i]];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
      return Error{"position of vertex " + std::to_string(model_.order[i]) + " is not finite"};
  }
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::vec3& q = p[model_.order[i]];
    pos_[4 * i] = q.x;
    pos_[4 * i + 1] = q.y;
    pos_[4 * i + 2] = q.z;
  }
  return {};
}

double SpringSolver::kineticEnergy() const {
  double e = 0.0;
  for (size_t i = 0; i < model_.vertexCount(); ++i)
    for (size_t c = 0; c < 3; ++c)
      e += 0.5 * model_.mass[i] * double(vel_[4 * i + c]) * vel_[4 * i + c];
  return e;
}

double SpringSolver::maxSpeed() const {
  double v2 = 0.0;
  for (size_t i = 0; i + 3 < vel_.size(); i += 4)
    v2 = std::max(v2, double(vel_[i]) * vel_[i] + double(vel_[i + 1]) * vel_[i + 1] +
                          double(vel_[i + 2]) * vel_[i + 2]);
  return std::sqrt(v2);
}

double SpringSolver::springEnergy() const {
  double e = 0.0;
  for (size_t s = 0; s < model_.springCount(); ++s) {
    const float* a = &pos_[4 * model_.springA[s]];
    const float* b = &pos_[4 * model_.springB[s]];
    const double d = length3(b[0] - a[0], b[1] - a[1], b[2] - a[2]) - model_.restLength[s];
    e += 0.5 * model_.stiffness[s] * d * d;
  }
  for (size_t i = 0; i + 3 < pos_.size(); i += 4) {
    double along = 0.0;
    for (size_t c = 0; c < 3; ++c) {
      const double d = pos_[i + c] - rest_[i + c];
      e += 0.5 * rest_[i + 3] * d * d;
      along += double(normal_[i + c]) * d;
    }
    e += 0.5 * normal_[i + 3] * along * along;
  }
  return e + hinges::energy(hingeView(), pos_.data());
}

size_t SpringSolver::contactsPushing() const {
  return contact_.pass ? contact_.pass->pushing() : 0;
}

void SpringSolver::StepThreadsDeleter::operator()(StepThreads* t) const {
  delete t;
}

SpringSolver::ContactHolder::ContactHolder() = default;
SpringSolver::ContactHolder::~ContactHolder() = default;
SpringSolver::ContactHolder::ContactHolder(ContactHolder&&) noexcept = default;
SpringSolver::ContactHolder& SpringSolver::ContactHolder::operator=(ContactHolder&&) noexcept =
    default;
SpringSolver::ContactHolder::ContactHolder(const ContactHolder& other)
    : pass(other.pass ? std::make_unique<SpringContact>(*other.pass) : nullptr) {}
SpringSolver::ContactHolder& SpringSolver::ContactHolder::operator=(const ContactHolder& other) {
  if (this != &other) pass = other.pass ? std::make_unique<SpringContact>(*other.pass) : nullptr;
  return *this;
}

}  // namespace mimic
