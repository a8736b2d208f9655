// How robustly a released pose comes back to rest: on the default face, the transferred face
// (tests/transfer_faces.h) and their coarse tessellations (2 samples per patch, no wrinkle
// refinement), every expression preset and every action alone at 1, 1.5 and 2 is set on the
// skin at rest and settled (to 0.05 mm/s within 8 s), then released (every amplitude 0) and
// settled again (to 0.02 mm/s within 8 s), and the largest vertex distance from the rest mesh
// is taken. A lip's free edge folded over onto the skin beside it (the lips' second rest
// state, docs/muscles.md, "The lips' hinges") stays millimetres off; a face that came back is
// within the settle's residual, about 0.002 mm.
//
// Each benchmark is one face under one variant of what a user or a machine can change: the
// settle loop's frame, the skin's damping, rest stiffness and vertex mass (a scene's `skin`),
// the lips' hinge stiffness, the lips' contact, the solver's threads, a release that ramps
// down over 0.2 s (as a timeline does) instead of a jump, or a release in mid-motion (0.15 s
// after the pose was set, before it settled). Counters:
//   max_off_um:   the largest distance from rest over every pose, micrometres (its pose and
//                 vertex in the label: the vertex's grid column and row, the row relative to
//                 the slit's upper lip row),
//   poses_off:    poses left more than 0.05 mm off rest,
//   unsettled:    poses whose release did not come to rest within 8 s,
//   poses:        poses measured.
//   build/tools/bench/release_bench --benchmark_filter='coarse_transferred/.*'
// docs/muscles.md ("The lips' hinges", Known limits) has the table this gives.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>

#include "../../tests/transfer_faces.h"
#include "mimic/mask/mask_io.h"
#include "mimic/sim/face_rig.h"
#include "mimic/transfer/mask_transfer.h"

namespace {

using namespace mimic;

const WrinkleMask* transferredMask() {
  static const std::unique_ptr<WrinkleMask> mask = []() -> std::unique_ptr<WrinkleMask> {
    Expected<WrinkleMask> m = testing_faces::broadTurnedMask();
    return m ? std::make_unique<WrinkleMask>(std::move(*m)) : nullptr;
  }();
  return mask.get();
}

struct FaceKind {
  const char* name;
  bool transferred, coarse;
};

struct Variant {
  const char* name;
  float frameTime = 1.0f / 60.0f;
  float damping = 1.0f, restStiffness = 1.0f, mass = 1.0f, hinge = 1.0f;  // factors
  bool contact = true;
  int threads = 1;
  double rampSeconds = 0.0;    // > 0: the amplitudes fall linearly to 0 over this time
  double releaseAfter = -1.0;  // >= 0: released this long after the pose was set, unsettled
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = [] {
    std::vector<Variant> out;
    auto add = [&](const char* name) -> Variant& { return out.emplace_back(Variant{name}); };
    add("base");
    add("frame_24").frameTime = 1.0f / 24.0f;
    add("frame_30").frameTime = 1.0f / 30.0f;
    add("frame_120").frameTime = 1.0f / 120.0f;
    add("damping_0.8").damping = 0.8f;
    add("damping_1.2").damping = 1.2f;
    add("rest_k_0.8").restStiffness = 0.8f;
    add("rest_k_1.2").restStiffness = 1.2f;
    add("mass_0.8").mass = 0.8f;
    add("mass_1.2").mass = 1.2f;
    add("hinge_0.75").hinge = 0.75f;
    add("hinge_1.25").hinge = 1.25f;
    add("no_contact").contact = false;
    add("threads_2").threads = 2;
    add("ramp_0.2s").rampSeconds = 0.2;
    add("mid_motion_0.15s").releaseAfter = 0.15;
    return out;
  }();
  return v;
}

std::unique_ptr<FaceRig> makeRig(const FaceKind& face, const Variant& v) {
  FaceRigOptions o;
  if (face.coarse) {
    o.tessellation.samplesPerPatch = 2;
    o.tessellation.wrinkleRefinement = 1;
  }
  o.solver.damping *= v.damping;
  o.solver.restStiffness *= v.restStiffness;  // a scene's skin.rest_stiffness (k_r)
  o.solver.threads = v.threads;
  o.springs.vertexMass *= v.mass;
  o.springs.hingeStiffness *= v.hinge;
  if (!v.contact) o.lipContactRows = 0;
  const WrinkleMask* mask = face.transferred ? transferredMask() : &referenceMask();
  if (!mask) return nullptr;
  Expected<FaceRig> rig = FaceRig::create(*mask, o);
  if (!rig) return nullptr;
  return std::make_unique<FaceRig>(std::move(*rig));
}

struct Pose {
  std::string name;
  std::vector<double> amplitudes;
};

std::vector<Pose> poses(const FaceRig& rig) {
  std::vector<Pose> out;
  for (const char* p :
       {"disgust", "surprise", "happiness_1", "happiness_2", "scepticism", "really"})
    out.push_back({p, *rig.muscles().expressionAmplitudes(p)});
  for (size_t a = 0; a < rig.muscles().actionCount(); ++a)
    for (const double amp : {1.0, 1.5, 2.0}) {
      std::vector<double> amps(rig.muscles().actionCount(), 0.0);
      amps[a] = amp;
      char name[96];
      std::snprintf(name, sizeof name, "%s=%.1f", rig.muscles().action(a).id.c_str(), amp);
      out.push_back({name, amps});
    }
  return out;
}

struct Outcome {
  double off = 0.0;
  uint32_t vertex = 0;
  bool settled = false;
};

Outcome releaseOnce(FaceRig& rig, const Variant& v, const std::vector<double>& amps) {
  SettleOptions pose, back;
  pose.frameTime = back.frameTime = v.frameTime;
  pose.maxSeconds = back.maxSeconds = 8.0;
  pose.speedTolerance = 0.05;
  back.speedTolerance = 0.02;
  rig.resetToRest();
  (void)rig.setAmplitudes(amps);
  if (v.releaseAfter >= 0.0)
    for (double t = 0.0; t < v.releaseAfter - 1e-9; t += v.frameTime) rig.advance(v.frameTime);
  else
    rig.settle(pose);
  if (v.rampSeconds > 0.0) {
    const int frames = std::max(1, int(std::lround(v.rampSeconds / v.frameTime)));
    std::vector<double> a(amps.size());
    for (int f = 1; f < frames; ++f) {
      const double w = 1.0 - double(f) / frames;
      for (size_t k = 0; k < a.size(); ++k) a[k] = w * amps[k];
      (void)rig.setAmplitudes(a);
      rig.advance(v.frameTime);
    }
  }
  (void)rig.setAmplitudes(std::vector<double>(amps.size(), 0.0));
  Outcome out;
  out.settled = rig.settle(back).converged;
  const std::vector<glm::vec3> p = rig.positions();
  const std::vector<glm::vec3>& rest = rig.restMesh().mesh.positions;
  for (uint32_t i = 0; i < p.size(); ++i) {
    const double d = glm::length(glm::dvec3(p[i]) - glm::dvec3(rest[i]));
    if (d > out.off) out = {d, i, out.settled};
  }
  return out;
}

void releaseAll(benchmark::State& state, FaceKind face, Variant v) {
  std::unique_ptr<FaceRig> rig = makeRig(face, v);
  if (!rig) {
    state.SkipWithError("could not build the face");
    return;
  }
  const std::vector<Pose> all = poses(*rig);
  const MaskMesh& mm = rig->restMesh();
  std::string worst = "-";
  double maxOff = 0.0;
  int off = 0, unsettled = 0;
  std::string offList;
  for (auto _ : state)
    for (const Pose& p : all) {
      const Outcome o = releaseOnce(*rig, v, p.amplitudes);
      off += o.off > 0.05;
      unsettled += !o.settled;
      if (o.off > 0.05) {
        char s[128];
        std::snprintf(s, sizeof s, " %s:%.3f", p.name.c_str(), o.off);
        offList += s;
      }
      if (o.off > maxOff) {
        maxOff = o.off;
        const int c = int(o.vertex) % mm.columns, r = int(o.vertex) / mm.columns;
        char s[160];
        std::snprintf(s, sizeof s, "%s v%u (col %d, row %d = slit%+d)", p.name.c_str(), o.vertex, c,
                      r, mm.mouth ? r - mm.mouth->row : 0);
        worst = s;
      }
    }
  state.counters["max_off_um"] = 1000.0 * maxOff;
  state.counters["poses_off"] = off;
  state.counters["unsettled"] = unsettled;
  state.counters["poses"] = double(all.size());
  state.SetLabel(worst + (offList.empty() ? "" : " | off:" + offList));
}

const bool kRegistered = [] {
  const FaceKind faces[] = {{"default", false, false},
                            {"transferred", true, false},
                            {"coarse_default", false, true},
                            {"coarse_transferred", true, true}};
  for (const FaceKind& f : faces)
    for (const Variant& v : variants())
      benchmark::RegisterBenchmark((std::string(f.name) + "/" + v.name).c_str(), releaseAll, f, v)
          ->Iterations(1)
          ->Unit(benchmark::kSecond);
  return true;
}();

}  // namespace
