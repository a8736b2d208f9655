// The folds every facial action makes, alone at amplitudes 0.5, 1, 1.5 and 2, and every
// expression preset, on the default face and on a transferred face (tests/transfer_faces.h):
// the skin settled to rest (FaceRig::settle's defaults), then
//   turned_over: triangles whose normal turned by more than 90 degrees from the rest mesh's
//                (sim_skin_quality_test's measure),
//   max_crease_deg: the largest angle between the normals of two triangles sharing an edge,
//   crease_increase_deg: the largest increase of that angle over the rest mesh's (the rest
//                mesh has creases of its own: 67 degrees at the mouth line of the default face),
//   frames: 1/60 s frames to rest.
// The time is that of settling one pose. docs/muscles.md has the table this gives.
//   build/tools/bench/skin_folds_bench --benchmark_filter='default/.*/1.0'
#include <algorithm>
#include <array>
#include <cmath>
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

glm::dvec3 faceNormal(const std::vector<glm::vec3>& p, const std::array<uint32_t, 3>& t) {
  const glm::dvec3 a(p[t[0]]), b(p[t[1]]), c(p[t[2]]);
  const glm::dvec3 n = glm::cross(b - a, c - a);
  const double l = glm::length(n);
  return l > 0.0 ? n / l : glm::dvec3(0.0);
}

// Pairs of triangles sharing an edge.
std::vector<std::array<uint32_t, 2>> neighbours(const TriMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> first;
  std::vector<std::array<uint32_t, 2>> out;
  for (uint32_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = m.triangles[f][k], b = m.triangles[f][(k + 1) % 3];
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      const auto it = first.find(key);
      if (it == first.end())
        first.emplace(key, f);
      else
        out.push_back({it->second, f});
    }
  return out;
}

double angleDeg(const glm::dvec3& a, const glm::dvec3& b) {
  return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) * 180.0 / M_PI;
}

struct Face {
  std::unique_ptr<FaceRig> rig;
  std::vector<std::array<uint32_t, 2>> pairs;
  std::vector<double> restCrease;  // per pair
};

Face& face(bool transferred) {
  static std::map<bool, Face> faces;
  Face& f = faces[transferred];
  if (f.rig) return f;
  WrinkleMask mask = referenceMask();
  if (transferred) {
    Expected<WrinkleMask> m = testing_faces::broadTurnedMask();
    if (!m) return f;
    mask = std::move(*m);
  }
  Expected<FaceRig> rig = FaceRig::create(mask);
  if (!rig) return f;
  f.rig = std::make_unique<FaceRig>(std::move(*rig));
  const TriMesh& rest = f.rig->restMesh().mesh;
  f.pairs = neighbours(rest);
  for (const auto& p : f.pairs)
    f.restCrease.push_back(angleDeg(faceNormal(rest.positions, rest.triangles[p[0]]),
                                    faceNormal(rest.positions, rest.triangles[p[1]])));
  return f;
}

void settleAndMeasure(benchmark::State& state, bool transferred, const std::string& action,
                      double amplitude, const std::string& preset) {
  Face& f = face(transferred);
  if (!f.rig) {
    state.SkipWithError("could not build the face");
    return;
  }
  FaceRig& rig = *f.rig;
  std::vector<double> amps(rig.muscles().actionCount(), 0.0);
  if (preset.empty()) {
    amps[*rig.muscles().find(action)] = amplitude;
  } else {
    amps = *rig.muscles().expressionAmplitudes(preset);
  }
  SettleSummary s;
  for (auto _ : state) {
    rig.resetToRest();
    if (!rig.setAmplitudes(amps).ok()) {
      state.SkipWithError("bad amplitudes");
      return;
    }
    s = rig.settle();
  }
  const TriMesh& rest = rig.restMesh().mesh;
  const std::vector<glm::vec3> posed = rig.positions();
  std::vector<glm::dvec3> n(rest.triangles.size());
  int turned = 0;
  for (size_t t = 0; t < n.size(); ++t) {
    n[t] = faceNormal(posed, rest.triangles[t]);
    turned += glm::dot(faceNormal(rest.positions, rest.triangles[t]), n[t]) < 0.0;
  }
  double crease = 0.0, increase = 0.0;
  for (size_t k = 0; k < f.pairs.size(); ++k) {
    const double a = angleDeg(n[f.pairs[k][0]], n[f.pairs[k][1]]);
    crease = std::max(crease, a);
    increase = std::max(increase, a - f.restCrease[k]);
  }
  state.counters["turned_over"] = turned;
  state.counters["max_crease_deg"] = crease;
  state.counters["crease_increase_deg"] = increase;
  state.counters["frames"] = s.frames;
  state.counters["converged"] = s.converged;
}

// One benchmark per face, action (or preset) and amplitude, named face/action/amplitude.
const bool kRegistered = [] {
  const std::vector<std::string> presets = {"neutral",     "disgust",    "surprise", "happiness_1",
                                            "happiness_2", "scepticism", "really"};
  for (const bool transferred : {false, true}) {
    const std::string faceName = transferred ? "transferred" : "default";
    for (const FacialAction& a : referenceMask().actions)
      for (const double amp : {0.5, 1.0, 1.5, 2.0}) {
        char name[160];
        std::snprintf(name, sizeof name, "%s/%s/%.1f", faceName.c_str(), a.id.c_str(), amp);
        benchmark::RegisterBenchmark(name, settleAndMeasure, transferred, a.id, amp, "")
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);
      }
    for (const std::string& p : presets)
      benchmark::RegisterBenchmark((faceName + "/preset/" + p).c_str(), settleAndMeasure,
                                   transferred, "", 1.0, p)
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
  }
  return true;
}();

}  // namespace
