// mimic transfer --face MESH --landmarks FILE [--mask MASK] [--face-units U] --out SCENE.mimic
//                [--report FILE.json] [--json]
// mimic transfer --scene SCENE.mimic [--report FILE.json] [--json]
//
// Transfers the reference wrinkle mask (or MASK) onto a new face (paper section 3.2,
// mask_transfer.h) and writes a scene whose face is the transferred mask on that surface:
//   SCENE.mimic           the scene; face: {mask, mesh, landmarks}, paths relative to it
//   SCENE.mask.json       the transferred mask (its control grid lies on the new face)
//   SCENE.transfer.json   where the relaxation stopped, to rerun from
//   SCENE.face.ply        only with --face-units other than mm: the face in millimetres
// With --scene, the transfer is rerun on the scene's face and landmarks (edit the landmarks
// file to move points), starting from the stored state rather than from scratch, and the
// scene's mask file and state are rewritten; the rest of the scene is left as it is.
//
// The report (--report, --json) gives the landmark residuals, how the mask was projected, the
// distance of the transferred wrinkles to the face, the spring energy and the time taken.
// Exit codes: 0 done; 1 bad data (unreadable mesh or landmarks, a landmark off the face, not a
// face, ...): one line naming the file and the problem; 2 usage.
#include <filesystem>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "command.h"
#include "face_source.h"
#include "mimic/io/mesh_io.h"
#include "mimic/transfer/mask_transfer.h"
#include "mimic/transfer/transfer_files.h"
#include "mimic/util/atomic_file.h"

namespace mimic::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
constexpr const char* kName = "transfer";

struct Opts {
  std::string face, landmarks, mask, out, scene, report;
  std::string faceUnits = "mm";
  bool json = false;
};

Json vec(const glm::dvec3& v) {
  return Json::array({v.x, v.y, v.z});
}

Json cylinderJson(const Cylinder& c) {
  return {{"origin", vec(c.origin)}, {"axis", vec(c.axis)}, {"radius", c.radius}};
}

Json reportJson(const TransferReport& r, const SceneFace& face, size_t vertices) {
  Json residuals = Json::object();
  for (const LandmarkResidual& l : r.landmarks) residuals[l.id] = l.distance;
  const RelaxationSummary& x = r.relaxation;
  return {
      {"face", face.mesh.string()},
      {"vertices", vertices},
      {"landmarks", face.landmarks.string()},
      {"mask", face.mask.string()},
      {"restarted", r.restarted},
      {"landmark_residuals_mm", std::move(residuals)},
      {"max_landmark_residual_mm", r.maxLandmarkResidual},
      {"max_chart_residual_mm", r.maxChartResidual},
      {"projection",
       {{"by_ray", r.projectedByRay},
        {"by_fallback", r.projectedByFallback},
        {"extrapolated", r.extrapolated},
        {"ray_fraction", r.rayFraction}}},
      {"wrinkle_distance_mm", {{"mean", r.meanWrinkleDistance}, {"max", r.maxWrinkleDistance}}},
      {"spring_energy", {{"before", x.initialEnergy}, {"after", x.finalEnergy}}},
      {"relaxation",
       {{"iterations", x.iterations},
        {"first_pass_iterations", r.firstPassIterations},
        {"correction_passes", r.correctionPasses},
        {"converged", x.converged},
        {"reason", x.reason}}},
      {"cylinders",
       {{"reference", cylinderJson(r.referenceCylinder)}, {"face", cylinderJson(r.faceCylinder)}}},
      {"seconds", r.seconds}};
}

void printText(const fs::path& scene, const TransferReport& r) {
  std::printf(
      "%s: mask transferred%s in %.2f s\n"
      "  landmarks: %zu, max residual %.3f mm\n"
      "  projection: %zu control points by ray (%.1f %%), %zu filled where the ray "
      "missed, %zu extrapolated\n"
      "  wrinkles to face: mean %.4f mm, max %.4f mm\n"
      "  springs: energy %.6g -> %.6g, %d steps (%d in the first pass), %d target corrections, "
      "%s\n",
      scene.string().c_str(), r.restarted ? " (rerun from the stored state)" : "", r.seconds,
      r.landmarks.size(), r.maxLandmarkResidual, r.projectedByRay, 100.0 * r.rayFraction,
      r.projectedByFallback, r.extrapolated, r.meanWrinkleDistance, r.maxWrinkleDistance,
      r.relaxation.initialEnergy, r.relaxation.finalEnergy, r.relaxation.iterations,
      r.firstPassIterations, r.correctionPasses, r.relaxation.reason.c_str());
}

struct Inputs {
  WrinkleMask reference;
  std::string referencePath;  // empty: built-in
  TriMesh face;
  Landmarks landmarks;
};

// The report of a run: to --report (atomically), and as JSON or text on stdout.
int emitReport(const Opts& o, const fs::path& scene, const TransferReport& rep,
               const SceneFace& face, size_t vertices) {
  const Json report = reportJson(rep, face, vertices);
  if (!o.report.empty())
    if (Status st = writeFileAtomically(o.report, report.dump(2) + "\n"); !st)
      return fail(kName, st.error().message);
  if (o.json)
    std::cout << report.dump(2) << "\n";
  else
    printText(scene, rep);
  return kExitOk;
}

int runNew(const Opts& o) {
  const fs::path out = o.out;
  Expected<double> units = parseLengthUnits(o.faceUnits, "--face-units");
  if (!units) return fail(kName, units.error().message, kExitUsage);
  Inputs in;
  Expected<WrinkleMask> ref = loadMaskOrDefault(o.mask);
  if (!ref) return fail(kName, ref.error().message);
  in.reference = std::move(*ref);
  in.referencePath = o.mask;
  Expected<TriMesh> face = readTransferFace(o.face, *units);
  if (!face) return fail(kName, face.error().message);
  in.face = std::move(*face);
  Expected<Landmarks> lm = loadLandmarks(o.landmarks);
  if (!lm) return fail(kName, lm.error().message);
  in.landmarks = std::move(*lm);

  Expected<TransferResult> r = transferMask(in.reference, in.face, in.landmarks);
  if (!r) return fail(kName, r.error().message);
  const StoredTransferState state{r->state, in.referencePath};
  TransferSceneFiles files;
  files.face = &in.face;
  if (*units == 1.0) files.faceFile = o.face;  // otherwise S.face.ply, in mm
  files.landmarks = &in.landmarks;
  files.landmarksFile = o.landmarks;
  files.mask = &r->mask;
  files.state = &state;
  Expected<SceneFace> written = writeTransferScene(out, Scene{}, files);
  if (!written) return fail(kName, written.error().message);

  return emitReport(o, out, r->report, *written, in.face.vertexCount());
}

int runRerun(const Opts& o) {
  const fs::path scenePath = o.scene;
  Expected<Scene> scene = loadScene(scenePath);
  if (!scene) return fail(kName, scene.error().message);
  const SceneFace& sf = scene->face;
  if (sf.mask.empty() || sf.mesh.empty() || sf.landmarks.empty())
    return fail(kName, scenePath.string() +
                           ": /face: needs mask, mesh and landmarks (a scene written by mimic "
                           "transfer --out)");
  Expected<StoredTransferState> stored =
      loadTransferState(besideScene(scenePath, ".transfer.json"));
  if (!stored) return fail(kName, stored.error().message);
  Expected<WrinkleMask> ref = loadMaskOrDefault(stored->referenceMask.string());
  if (!ref) return fail(kName, ref.error().message);
  Expected<TriMesh> face = readTransferFace(sf.mesh, 1.0);
  if (!face) return fail(kName, face.error().message);
  Expected<Landmarks> lm = loadLandmarks(sf.landmarks);
  if (!lm) return fail(kName, lm.error().message);

  Expected<TransferResult> r = transferMask(*ref, *face, *lm, {}, &stored->state);
  if (!r) return fail(kName, r.error().message);
  if (Status st = saveMask(sf.mask, r->mask); !st) return fail(kName, st.error().message);
  if (Status st = saveTransferState(besideScene(scenePath, ".transfer.json"),
                                    {r->state, stored->referenceMask});
      !st)
    return fail(kName, st.error().message);

  return emitReport(o, scenePath, r->report, sf, face->vertexCount());
}

}  // namespace

void addTransferCommand(CLI::App& app, CommandList& commands) {
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      kName, "Transfer the wrinkle mask onto a new face from its landmarks (paper section 3.2)");
  CLI::Option* face =
      sub->add_option("--face", o->face, "the new face's mesh (OBJ, PLY, OFF, STL, glTF)");
  CLI::Option* lm = sub->add_option(
      "--landmarks", o->landmarks,
      "landmarks JSON {\"units\": \"mm\", \"landmarks\": {\"nose_tip\": [x, y, z], ...}}");
  CLI::Option* mask =
      sub->add_option("--mask", o->mask, "mask to transfer (default: the built-in reference mask)");
  CLI::Option* units = sub->add_option("--face-units", o->faceUnits,
                                       "the mesh's unit: mm (default), cm, m or mm per unit");
  CLI::Option* out = sub->add_option("--out,-o", o->out, "scene file to write (SCENE.mimic)");
  CLI::Option* scene = sub->add_option(
      "--scene", o->scene, "rerun the transfer of this scene (after editing its landmarks)");
  sub->add_option("--report", o->report, "write the transfer report as JSON");
  sub->add_flag("--json", o->json, "print the report as JSON");
  scene->excludes(face)->excludes(lm)->excludes(mask)->excludes(units)->excludes(out);
  commands.push_back({sub, [o]() -> int {
                        if (!o->scene.empty()) return runRerun(*o);
                        if (o->face.empty() || o->landmarks.empty() || o->out.empty())
                          return fail(kName,
                                      "needs --face, --landmarks and --out (or --scene to rerun)",
                                      kExitUsage);
                        return runNew(*o);
                      }});
}

}  // namespace mimic::app
