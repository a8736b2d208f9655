#pragma once
// The sprung skin of paper eq. 9, integrated explicitly:
//   m_i a_i = sum_j k_ij (|P_i P_j| - |P0_i P0_j|) P_i P_j / |P_i P_j| - h v_i + F_ext + F_r,
//   F_r = s_i (k_r (P0_i - P_i) + k_n n0_i n0_i^T (P0_i - P_i))
// (the paper's feedback F_r = k P_i P0_i, stiffer along the rest normal n0, see below, scaled
// per node by s_i, SpringModelOptions::restScale), plus
// the optional hinges' -k (theta - theta0) dtheta/dP_i (see SpringModelOptions::hingeEdges).
//
// Contract. buildSpringModel() turns a triangle mesh into a spring network: one spring per
// edge, plus one bending spring across every interior edge (joining the two opposite
// vertices) so that the skin resists folding without a bending energy, and optionally signed
// hinges on chosen edges (SpringModelOptions::hingeEdges: a bending spring cannot tell a crease
// from the same crease folded the other way, a hinge can). Stiffness may vary per
// vertex (the spring takes the mean of its ends), so thin eyelids and a stiff nose coexist.
// Units: millimetres, grams, seconds; forces in g mm / s^2 (micronewtons).
//
// SpringSolver owns the state (positions, velocities: plain float arrays, four floats per
// vertex, in an internal cache-friendly vertex order chosen when the model is built) and
// advances it with symplectic Euler. A step is one sweep over the springs sorted by their
// smaller end, integrating each vertex as soon as its springs are summed (see step()).
// advance(frameTime) splits the frame into substeps no longer than the stable step computed
// from the stiffest node (Gershgorin bound on M^-1 K), several substeps per pass over memory
// (step(dt, count)); damping is applied as the exact decay
// exp(-h dt / m), which is stable for any h. So no option value that passes validate() can
// make the state explode or become NaN. With zero external force a mesh at rest stays exactly
// at rest. Positions in and out are in the mesh's own vertex order.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/geometry/mesh.h"
#include "mimic/util/expected.h"

namespace mimic {

struct SpringModelOptions {
  float edgeStiffness = 200.0f;       // k of the edge springs, g/s^2
  float bendStiffness = 40.0f;        // k of the bending springs
  float vertexMass = 0.05f;           // grams per vertex
  std::vector<float> stiffnessScale;  // optional, per vertex (multiplies k), size = vertices
  // Optional, per vertex (size = vertices): multiplies the rest feedback's k_r and k_n
  // (SpringSolverOptions restStiffness, restNormalStiffness) at that node. FaceRig gives a node
  // larger than the default grid's max(1, A / kRestReferenceArea), so a coarse grid's big nodes
  // are not tied down less per mm^2 than the default grid's (restAreaScale). In [0, 1000].
  std::vector<float> restScale;
  // Give nodes with stiffer springs proportionally more mass (see buildSpringModel), so a
  // stiff nose does not shrink the whole face's time step, and hinge nodes the mass that keeps
  // them within the stiffest node's bound. Statics are unchanged.
  bool scaleMassWithStiffness = true;
  // Two surfaces of the mesh (triangles, mesh vertex indices; may be empty) that must not pass
  // through each other, such as the two lips: after each step's velocity update, a vertex of
  // one and its closest point on the other, or an edge of each, that would come closer than
  // `contactThickness` get an inelastic impulse that stops their approach there, and where
  // they are already closer, a push apart of a fraction of the overlap. Neither enters the
  // stable step, and a step with no pair that close is the step without contact, bit for bit
  // (see docs/muscles.md, "Contact between the lips").
  std::vector<std::array<uint32_t, 3>> contactFirst, contactSecond;
  float contactThickness = 0.5f;  // mm; below the surfaces' distance at rest
  // Signed hinges on these interior edges (mesh vertex pairs, each shared by two consistently
  // oriented triangles): energy 1/2 k (theta - theta0)^2 on the signed dihedral angle theta,
  // k = hingeStiffness (g mm^2/s^2 per rad^2) times the mean stiffness scale of the edge's ends.
  std::vector<std::array<uint32_t, 2>> hingeEdges;
  float hingeStiffness = 120.0f;
  // Optional, per hinge edge (size = hingeEdges): multiplies hingeStiffness, so that hinges of
  // different stiffness share one model (FaceRig: the lips' free edges and the mentolabial
  // groove) and the mass scaling sees each at its own. In [0, 1000].
  std::vector<float> hingeScale;
  Status validate(size_t vertexCount) const;
};

// Plain data: the network in the solver's vertex order.
struct SpringModel {
  std::vector<uint32_t> order;             // order[internal] = mesh vertex
  std::vector<uint32_t> inverse;           // inverse[mesh vertex] = internal
  std::vector<uint32_t> springA, springB;  // internal vertex indices, springA < springB
  std::vector<float> restLength, stiffness;
  std::vector<float> restX, restY, restZ;  // P0, internal order
  std::vector<float> normal;               // rest normals, xyz interleaved, internal order
  std::vector<float> mass;
  std::vector<float> restScale;  // per vertex, multiplies k_r and k_n (empty: all ones)
  // The contact surfaces (internal vertex indices) and their thickness, as in
  // SpringModelOptions.
  std::vector<std::array<uint32_t, 3>> contactFirst, contactSecond;
  float contactThickness = 0.0f;
  // Signed hinges, internal indices: the shared edge's ends, then the wings (a in the triangle
  // e0 e1 a, b in e1 e0 b, both counter-clockwise), their stiffness and rest angle, and per
  // hinge the wings' |n|^2 below which the hinge fades out (a tenth of the rest values).
  std::vector<std::array<uint32_t, 4>> hinges;
  std::vector<float> hingeStiffness, hingeRestAngle, hingeFade;
  size_t vertexCount() const { return mass.size(); }
  size_t springCount() const { return springA.size(); }
  size_t hingeCount() const { return hinges.size(); }
};

Expected<SpringModel> buildSpringModel(const TriMesh& mesh, const SpringModelOptions& options = {});

class SpringContact;
namespace sweep {
struct Sweep;
struct Cursor;
}  // namespace sweep
namespace hinges {
struct HingeView;
}  // namespace hinges

// The instruction set the step runs on. All give the same bits (same IEEE operations in the same
// order, no FMA); the wider ones are faster. kAuto takes the widest this CPU supports.
enum class SimdKernel { kAuto, kPortable, kAvx2, kAvx512 };
const char* simdKernelName(SimdKernel kernel);
// Whether this build and this CPU can run `kernel` (kAuto and kPortable always can).
bool simdKernelSupported(SimdKernel kernel);

struct SpringSolverOptions {
  float damping = 2.0f;         // h, g/s
  float restStiffness = 20.0f;  // k of the rest feedback force F_r = k (P0 - P), g/s^2
  // Extra feedback along the rest normal: the skin slides over the tissue beneath more easily
  // than it sinks into it or lifts off it, and this keeps a compressed sheet from buckling
  // into the triangulation. F_r += k_n n n^T (P0 - P).
  float restNormalStiffness = 400.0f;
  // Fraction of the stable step actually used, (0, 1]. The Gershgorin bound is an upper bound
  // of the stiffest mode, so any value up to 1 is stable; 0.8 leaves room for the springs'
  // nonlinearity.
  float safety = 0.8f;
  int maxSubsteps = 10000;  // a frame never takes more (it then reports it could not)
  SimdKernel kernel = SimdKernel::kAuto;
  // Threads for a frame's substeps, [1, 8]: substep t runs on thread t mod `threads`, each a
  // few chunks behind the one before (see step(dt, count)), with the same bits as one thread.
  int threads = 1;
  Status validate() const;  // also refuses a kernel this CPU cannot run
};

struct StepSummary {
  int substeps = 0;
  float substep = 0.0f;      // seconds
  bool clamped = false;      // maxSubsteps was hit: the frame advanced less than asked
  double kineticEnergy = 0;  // after the frame
};

// The solver's whole dynamic state, copied out exactly (internal layout and vertex order, which
// only the solver that produced it reads back): an exact checkpoint, so that resuming from it
// gives the same bytes as never having stopped.
struct SpringState {
  std::vector<float> position, velocity;
  bool operator==(const SpringState&) const = default;
};

// The most vertices a solver takes (its kernels address a vertex by a 32-bit float offset).
constexpr size_t kMaxSolverVertices = size_t(1) << 30;

class SpringSolver {
 public:
  // Preconditions: options.validate() is ok and the model has at most kMaxSolverVertices
  // vertices (both checked by create()).
  SpringSolver(SpringModel model, const SpringSolverOptions& options);
  static Expected<SpringSolver> create(SpringModel model, const SpringSolverOptions& options);

  // The largest stable substep for this model and these options, in seconds.
  float stableTimeStep() const { return stableDt_; }

  // External forces per vertex in mesh order (empty = none); they stay until changed.
  Status setExternalForces(const std::vector<glm::vec3>& forces);
  // One symplectic-Euler step of exactly dt seconds (dt <= stableTimeStep() for stability).
  // All forces come from the positions at the start of the step. Single-threaded and
  // deterministic: the same state, forces and dt give the same bits, on any x86-64 (the AVX2
  // and SSE2 kernels run the same IEEE operations) and whether or not the run was interrupted
  // and resumed from a checkpoint. Summation order, per vertex: the rest feedback
  // (F_ext + k_r,i (P0 - P) + k_n,i n n.(P0 - P), k_r,i = k_r s_i and k_n,i = k_n s_i in float)
  // plus the hinge forces (in hinge order) and the
  // spring forces, which are summed in the order of the springs sorted by their smaller end (a
  // vertex's own springs as the smaller end first added together, then to the sum so far); the
  // kernels accumulate the sum negated and subtract it, which is the same value up to the sign
  // of a zero.
  void step(float dt);
  // `count` steps of dt: the same bits as calling step(dt) `count` times, but up to four steps
  // share one pass over memory (each follows the one before a few hundred springs behind, on
  // data still in cache), or with options.threads > 1 consecutive steps run on different
  // threads, each following the one before the same way. With contact surfaces each step runs
  // alone, followed by the contact's velocity filter (spring_contact.h).
  void step(float dt, int count);
  // Advances one animation frame of `frameTime` seconds in stable substeps.
  StepSummary advance(float frameTime);

  void resetToRest();
  SpringState state() const;
  // Error (and no change) for a state of another model (wrong sizes) or with non-finite values.
  Status setState(const SpringState& state);
  std::vector<glm::vec3> positions() const;  // mesh order
  Status setPositions(const std::vector<glm::vec3>& positions);
  double kineticEnergy() const;
  double maxSpeed() const;  // mm/s, the fastest node
  double springEnergy() const;
  // How many vertex-triangle and edge-edge contacts the last step's contact filter stopped or
  // pushed apart (0 without contact surfaces).
  size_t contactsPushing() const;
  const SpringModel& model() const { return model_; }
  SimdKernel kernel() const { return kernel_; }  // the one that runs (never kAuto)

 private:
  void computeStableStep();
  void buildSweep();
  float restStiffness(size_t i) const;  // node i's k_r and k_n (internal order)
  float restNormalStiffness(size_t i) const;
  hinges::HingeView hingeView() const;

  SpringModel model_;
  SpringSolverOptions options_;
  // Per-vertex attributes, four floats per vertex (x, y, z, 0): a spring reads each end with
  // one aligned 16-byte load, in one cache line. rest_ and normal_ carry the node's k_r and
  // k_n (scaled by restScale) in their fourth float instead, read with the same load.
  std::vector<float> pos_, vel_, force_, external_, rest_, normal_;
  std::vector<float> invMass_;
  std::vector<float> decay_, dtInvMass_;  // per vertex, for the substep decayDt_
  float decayDt_ = -1.0f;
  float stableDt_ = 0.0f;
  // The springs in the step's order (by smaller end, which comes first), padded to whole
  // groups of the kernel with zero-stiffness, zero-length springs.
  std::vector<uint32_t> sweepA_, sweepB_;
  std::vector<float> sweepK_, sweepL_;
  std::vector<uint32_t> sweepReach_;  // per chunk of the sweep, see buildSweep()
  // The hinges' ends as float offsets, and where the step runs their pass (see buildSweep()).
  std::vector<uint32_t> hingeEnds_;
  size_t hingeChunk_ = 0, hingeNeeds_ = 0;
  SimdKernel kernel_ = SimdKernel::kPortable;
  void (*steps_)(const sweep::Sweep&, int) = nullptr;
  void (*chunk_)(const sweep::Sweep&, sweep::Cursor&) = nullptr;
  class StepThreads;
  struct StepThreadsDeleter {
    void operator()(StepThreads* t) const;
  };
  // The worker threads, made on first use; a copy of the solver makes its own.
  struct ThreadsHolder {
    std::unique_ptr<StepThreads, StepThreadsDeleter> pool;
    ThreadsHolder() = default;
    ThreadsHolder(const ThreadsHolder&) {}
    ThreadsHolder& operator=(const ThreadsHolder&) {
      pool.reset();
      return *this;
    }
    ThreadsHolder(ThreadsHolder&&) = default;
    ThreadsHolder& operator=(ThreadsHolder&&) = default;
  };
  ThreadsHolder threads_;
  // The contact pass (spring_contact.h), null without contact surfaces; copied with the solver.
  struct ContactHolder {
    std::unique_ptr<SpringContact> pass;
    ContactHolder();
    ~ContactHolder();
    ContactHolder(const ContactHolder& other);
    ContactHolder& operator=(const ContactHolder& other);
    ContactHolder(ContactHolder&&) noexcept;
    ContactHolder& operator=(ContactHolder&&) noexcept;
  };
  ContactHolder contact_;
};

}  // namespace mimic
