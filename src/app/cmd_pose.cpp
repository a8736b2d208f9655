// mimic pose (--preset NAME | --action ID=AMOUNT ...) --out FILE: simulate the sprung skin to
// rest under the given facial actions and write the posed mesh (same vertex order as
// `mimic export-face`). With --age, the wrinkle bulges of that age (and of the compression the
// actions cause) are added after the spring solve; the report gives every wrinkle's strain.
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "face_source.h"
#include "mimic/bulge/wrinkle_bulge.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mouth_cavity.h"
#include "mimic/sim/face_rig.h"
#include "mimic/util/atomic_file.h"

namespace mimic::app {
namespace {

using Json = nlohmann::json;

struct PoseOpts {
  std::string scene;
  std::string mask;
  double age = -1.0;  // < 0: no bulges
  std::vector<std::string> emphasis;
  std::string preset;
  std::vector<std::string> actions;
  std::string out;
  std::string report;
  bool json = false;
  double settleSeconds = SettleOptions{}.maxSeconds;
  int density = TessellationOptions{}.samplesPerPatch;
  int refinement = TessellationOptions{}.wrinkleRefinement;
  bool restPerNode = false;
};

// "zygomatic_major_l=0.8" -> (id, amount); a bare id means 1.
Expected<std::pair<std::string, double>> parseIdValue(const std::string& option,
                                                      const std::string& arg) {
  const size_t eq = arg.find('=');
  const std::string id = arg.substr(0, eq);
  if (id.empty()) return Error{option + " '" + arg + "': expected ID=AMOUNT"};
  if (eq == std::string::npos) return std::make_pair(id, 1.0);
  const std::string value = arg.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(v))
    return Error{option + " '" + arg + "': '" + value + "' is not a number"};
  return std::make_pair(id, v);
}

Status applyPose(const PoseOpts& o, FaceRig& rig) {
  if (!o.preset.empty())
    if (Status st = rig.setExpression(o.preset); !st) return st;
  for (const std::string& arg : o.actions) {
    Expected<std::pair<std::string, double>> a = parseIdValue("--action", arg);
    if (!a) return a.error();
    if (Status st = rig.setAmplitude(a->first, a->second); !st)
      return Error{"--action " + arg + ": " + st.error().message};
  }
  return {};
}

Expected<std::vector<double>> emphasisFor(const PoseOpts& o, const WrinkleMask& mask) {
  std::vector<double> e;
  for (const Wrinkle& w : mask.wrinkles) e.push_back(w.emphasis);
  for (const std::string& arg : o.emphasis) {
    Expected<std::pair<std::string, double>> a = parseIdValue("--emphasis", arg);
    if (!a) return a.error();
    size_t k = 0;
    while (k < mask.wrinkles.size() && mask.wrinkles[k].id != a->first) ++k;
    if (k == mask.wrinkles.size()) return Error{"--emphasis " + arg + ": unknown wrinkle"};
    if (!(a->second >= 0.0 && a->second <= 10.0))
      return Error{"--emphasis " + arg + ": must be in [0, 10]"};
    e[k] = a->second;
  }
  return e;
}

Json strainJson(const std::vector<WrinkleStrain>& strain) {
  Json out = Json::object();
  for (const WrinkleStrain& s : strain)
    out[s.id] = {{"mean", s.meanRatio}, {"min", s.minRatio}, {"max", s.maxRatio}};
  return out;
}

Json displacementJson(const FaceRig& rig, const std::vector<glm::vec3>& posed) {
  Json points = Json::object();
  for (const PointVertex& p : rig.restMesh().points) {
    const glm::vec3 d = posed[p.vertex] - rig.restMesh().mesh.positions[p.vertex];
    points[p.id] = {d.x, d.y, d.z};
  }
  return points;
}

int runPose(const PoseOpts& o) {
  const auto start = std::chrono::steady_clock::now();
  if (o.preset.empty() && o.actions.empty())
    return fail("pose", "give --preset NAME or at least one --action ID=AMOUNT", kExitUsage);
  if (Expected<MeshFormat> f = meshFormatFromPath(o.out); !f)
    return fail("pose", f.error().message);
  if (!o.scene.empty() && !o.mask.empty())
    return fail("pose", "give --scene or --mask, not both", kExitUsage);
  WrinkleMask mask;
  FaceRigOptions options;
  SkinAgeParameters skin;
  if (!o.scene.empty()) {
    Expected<SceneFaceSource> source = loadSceneFace(o.scene);
    if (!source) return fail("pose", source.error().message);
    mask = std::move(source->mask);
    options.springs = springModelOptions(source->scene.skin);
    options.solver = springSolverOptions(source->scene.skin);
    skin = skinAgeParameters(source->scene.skin);
  } else {
    Expected<WrinkleMask> m = loadMaskOrDefault(o.mask);
    if (!m) return fail("pose", m.error().message);
    mask = std::move(*m);
  }
  Expected<std::vector<double>> emphasis = emphasisFor(o, mask);
  if (!emphasis) return fail("pose", emphasis.error().message, kExitUsage);
  options.tessellation.samplesPerPatch = o.density;
  options.tessellation.wrinkleRefinement = o.refinement;
  if (o.restPerNode) options.restReferenceArea = 0.0;
  Expected<FaceRig> rig = FaceRig::create(mask, options);
  if (!rig) return fail("pose", rig.error().message);
  if (Status st = applyPose(o, *rig); !st) return fail("pose", st.error().message, kExitUsage);

  SettleOptions settle;
  settle.maxSeconds = o.settleSeconds;
  if (Status st = settle.validate(); !st) return fail("pose", st.error().message, kExitUsage);
  const SettleSummary s = rig->settle(settle);
  std::vector<glm::vec3> posed = rig->positions();

  Expected<WrinkleBulge> bulge = WrinkleBulge::create(rig->restMesh(), mask);
  if (!bulge) return fail("pose", bulge.error().message);
  const std::vector<WrinkleStrain> strain = bulge->strain(posed);
  BulgeSummary bulged;
  if (o.age >= 0.0) {
    BulgeParams params;
    params.age = o.age;
    params.skin = skin;
    params.emphasis = *emphasis;
    bulged = bulge->apply(posed, params);
    if (!bulged.ok) return fail("pose", "wrinkle bulges: " + bulged.message);
  }

  TriMesh skinMesh = rig->restMesh().mesh;
  skinMesh.positions = std::move(posed);
  skinMesh.normals = computeVertexNormals(skinMesh.positions, skinMesh.triangles);
  Expected<MouthCavity> cavity = MouthCavity::create(rig->restMesh());
  if (!cavity) return fail("pose", cavity.error().message);
  const FaceFile file = faceFile(rig->restMesh(), skinMesh, &*cavity);  // and the mouth's
  const TriMesh& mesh = file.mesh;
  MeshWriteOptions w;
  w.name = "mimic_posed_face";
  w.parts = file.parts;
  if (Status st = writeMesh(o.out, mesh, w); !st) return fail("pose", st.error().message);

  double maxMove = 0.0;
  for (size_t i = 0; i < skinMesh.positions.size(); ++i)
    maxMove = std::max(maxMove,
                       double(glm::length(mesh.positions[i] - rig->restMesh().mesh.positions[i])));
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Json report{{"out", o.out},
              {"converged", s.converged},
              {"simulated_seconds", s.seconds},
              {"frames", s.frames},
              {"max_speed_mm_s", s.maxSpeed},
              {"max_displacement_mm", maxMove},
              {"spring_energy", s.springEnergy},
              {"wall_seconds", wall},
              {"landmark_displacement_mm", displacementJson(*rig, mesh.positions)}};
  Json amps = Json::object();
  for (size_t i = 0; i < rig->amplitudes().size(); ++i)
    if (rig->amplitudes()[i] != 0.0) amps[rig->muscles().action(i).id] = rig->amplitudes()[i];
  report["amplitudes"] = std::move(amps);
  report["wrinkle_strain"] = strainJson(strain);
  if (o.age >= 0.0)
    report["bulges"] = {{"age", o.age},
                        {"sections", bulged.sections},
                        {"vertices_moved", bulged.verticesMoved},
                        {"max_depth_mm", bulged.maxDepth}};
  if (!o.report.empty())
    if (Status st = writeFileAtomically(o.report, report.dump(2) + "\n"); !st)
      return fail("pose", st.error().message);
  if (o.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "wrote " << o.out << ": " << mesh.vertexCount() << " vertices, "
              << (s.converged ? "at rest" : "NOT at rest") << " after " << s.frames << " frames ("
              << s.seconds << " s simulated, max speed " << s.maxSpeed
              << " mm/s); largest displacement " << maxMove << " mm\n";
  }
  if (!s.converged)
    std::cerr << "mimic pose: warning: the skin did not come to rest within " << o.settleSeconds
              << " s (max speed " << s.maxSpeed << " mm/s)\n";
  return kExitOk;
}

}  // namespace

void addPoseCommand(CLI::App& app, CommandList& commands) {
  auto o = std::make_shared<PoseOpts>();
  CLI::App* sub = app.add_subcommand(
      "pose", "Simulate the face to rest under facial actions and write the posed mesh");
  sub->add_option("--scene", o->scene, "scene whose face (and skin) to pose");
  sub->add_option("--mask", o->mask, "wrinkle mask JSON (default: the built-in reference mask)");
  sub->add_option("--age", o->age, "add the wrinkle bulges of this age (years)")
      ->check(CLI::Range(0.0, 150.0));
  sub->add_option("--emphasis", o->emphasis, "ID=X, a wrinkle's emphasis (repeatable)");
  sub->add_option("--preset", o->preset, "expression preset (see `mimic actions`)");
  sub->add_option("--action,-a", o->actions, "ID=AMOUNT, amplitude of one action (repeatable)");
  sub->add_option("--out,-o", o->out, "output mesh (.obj .ply .off .stl .gltf .glb)")->required();
  sub->add_option("--report", o->report, "write a JSON report here");
  sub->add_flag("--json", o->json, "print the report as JSON");
  sub->add_option("--settle-time", o->settleSeconds, "simulated seconds allowed to reach rest")
      ->check(CLI::Range(0.01, 600.0));
  sub->add_option("--density", o->density, "mesh samples per spline patch")
      ->check(CLI::Range(1, 64));
  sub->add_option("--refinement", o->refinement, "extra density factor around wrinkle lines")
      ->check(CLI::Range(1, 16));
  sub->add_flag("--rest-per-node", o->restPerNode,
                "the rest feedback per node everywhere, no floor per area of skin (to compare)");
  commands.push_back({sub, [o] { return runPose(*o); }});
}

}  // namespace mimic::app
