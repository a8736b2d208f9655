#pragma once
// The spring solver's inner loop (SpringSolver::step): one step's sweep over a chunk of springs,
// compiled once per instruction set (spring_sweep_<isa>.cpp, all with -ffp-contract=off), so
// that the solver can pick the widest one the CPU has at run time. Every kernel performs the
// same IEEE single-precision operations in the same order (no FMA, no reassociation), so they
// all give the same bits; spring_solver_test checks it. Internal to mimic_core.
#include <cstddef>
#include <cstdint>

namespace mimic::sweep {

// Springs go through the kernel four (SSE2) or eight (AVX2, AVX-512) at a time, so the model
// is padded to whole groups of eight; every kChunk springs the vertices whose forces are
// complete are integrated.
constexpr size_t kGroup = 8, kChunk = 128;
// At most this many steps share one pass over memory (see StepsFunction).
constexpr int kMaxFused = 4;

// Everything one step reads and writes.
struct Sweep {
  float* x;  // positions, 4 floats per vertex
  float* v;  // velocities
  float* f;  // minus the spring forces gathered so far this step (zero between steps)
  const float *ext, *rest, *normal, *decay, *dtInvMass;
  // Springs as float offsets of their ends (4 i for vertex i, so an end is one scaled-index
  // load), sorted by a < b, padded to kGroup.
  const uint32_t *a, *b;
  const float *k, *len0;
  // reach[c]: the highest vertex that the springs of chunks 0..c touch or integrate; the last
  // chunk's is `vertices` (it integrates them all).
  const uint32_t* reach;
  size_t vertices, springs;
  float kr, kn, dt;
  // An extra force pass of each step (the hinges, spring_hinges.h), or null. pass(passData, x, f)
  // adds minus its forces to f from the step's starting positions, just before the step sweeps
  // chunk passChunk (the first whose reach is a vertex the pass touches, so the step has not
  // touched them yet); a step that follows another waits there until that one has integrated
  // passNeeds vertices (every vertex the pass touches, so their positions are this step's and
  // their accumulators are cleared). A pass vertex's sum then starts with the pass's terms.
  void (*pass)(const void* data, const float* x, float* f) = nullptr;
  const void* passData = nullptr;
  size_t passChunk = 0, passNeeds = 0;
};

// Where one step's sweep has got to.
struct Cursor {
  static constexpr size_t kFinished = ~size_t(0);
  size_t s = 0;      // next spring, or kFinished
  size_t done = 0;   // vertices below this are integrated
  uint32_t cur = 0;  // the smaller end whose springs `run` is summing (a float offset)
  float run[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  bool finished() const { return s == kFinished; }
  // A step's cursor before its first chunk.
  static Cursor start(const Sweep& w) {
    Cursor c;
    c.cur = w.springs ? w.a[0] : 0;
    return c;
  }
};

// Moves one step's cursor over its next chunk of springs and integrates the vertices that chunk
// completes.
using ChunkFunction = void (*)(const Sweep&, Cursor&);
// 1 to kMaxFused consecutive steps in one pass over memory (temporal blocking): step t + 1
// follows step t a few chunks behind, while what step t wrote is still in cache. Step t + 1 may
// sweep a chunk once step t has integrated every vertex that chunk touches (reach < done), so it
// reads positions and velocities exactly as step t left them; step t never touches those
// vertices again (its remaining springs start above them), and each vertex's force accumulator
// belongs to one step at a time: step t + 1 only scatters into vertices step t has integrated
// and cleared. Every floating-point operation therefore sees the same operands in the same
// order as separate sweeps: the bits are the same.
using StepsFunction = void (*)(const Sweep&, int steps);

struct Kernel {
  ChunkFunction chunk = nullptr;
  StepsFunction steps = nullptr;
  explicit operator bool() const { return chunk != nullptr; }
};

// Empty where this build has no such kernel (another architecture or compiler).
Kernel portableKernel();  // SSE2 on x86-64, plain C++ elsewhere
Kernel avx2Kernel();      // the same operations in VEX encoding
Kernel avx512Kernel();    // the vertex integration four vertices per register

}  // namespace mimic::sweep
