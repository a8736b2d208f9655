// mimic export-face --out FILE: the default (or a given) face, tessellated into the sprung mesh.
// mimic export-wrinkles --out FILE.json: its wrinkles as 3D polylines and its points.
// Both take --mask MASK (a mask file) or --scene SCENE (the face of a scene, e.g. one written by
// `mimic transfer`: the mask transferred onto a new face, in that face's coordinates).
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "command.h"
#include "face_source.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mouth_cavity.h"
#include "mimic/util/atomic_file.h"

namespace mimic::app {
namespace {

using Json = nlohmann::json;

struct FaceOpts {
  std::string out;
  std::string mask;
  std::string scene;
  int density = TessellationOptions{}.samplesPerPatch;
  int refinement = TessellationOptions{}.wrinkleRefinement;
};

void addFaceOptions(CLI::App* sub, FaceOpts& o) {
  sub->add_option("--out,-o", o.out, "output file")->required();
  CLI::Option* mask =
      sub->add_option("--mask", o.mask, "wrinkle mask JSON (default: the built-in reference mask)");
  sub->add_option("--scene", o.scene, "the face of this scene (.mimic)")->excludes(mask);
  sub->add_option("--density", o.density, "mesh samples per spline patch")
      ->check(CLI::Range(1, 64));
  sub->add_option("--refinement", o.refinement, "extra density factor around wrinkle lines")
      ->check(CLI::Range(1, 16));
}

Expected<MaskMesh> buildFace(const FaceOpts& o) {
  Expected<WrinkleMask> mask = Error{};
  if (!o.scene.empty()) {
    Expected<SceneFaceSource> src = loadSceneFace(o.scene);
    if (!src) return src.error();
    mask = std::move(src->mask);
  } else {
    mask = loadMaskOrDefault(o.mask);
  }
  if (!mask) return mask.error();
  TessellationOptions t;
  t.samplesPerPatch = o.density;
  t.wrinkleRefinement = o.refinement;
  return tessellateMask(*mask, t);
}

// Polylines through the mesh vertices of each wrinkle: exactly what the sprung mesh carries.
Json wrinklesJson(const MaskMesh& mm) {
  Json ws = Json::object();
  for (const WrinkleVertices& w : mm.wrinkles) {
    Json line = Json::array();
    for (uint32_t v : w.vertices) {
      const glm::vec3& p = mm.mesh.positions[v];
      line.push_back({p.x, p.y, p.z});
    }
    ws[w.id] = std::move(line);
  }
  Json ps = Json::object();
  for (const PointVertex& p : mm.points) {
    const glm::vec3& x = mm.mesh.positions[p.vertex];
    ps[p.id] = {x.x, x.y, x.z};
  }
  return {{"units", "mm"}, {"wrinkles", std::move(ws)}, {"points", std::move(ps)}};
}

int runExportFace(const FaceOpts& o) {
  Expected<MaskMesh> mm = buildFace(o);
  if (!mm) return fail("export-face", mm.error().message);
  if (Expected<MeshFormat> f = meshFormatFromPath(o.out); !f)
    return fail("export-face", f.error().message);
  MeshWriteOptions w;
  w.name = o.scene.empty() && o.mask.empty() ? "mimic_default_face" : "mimic_face";
  Expected<MouthCavity> cavity = MouthCavity::create(*mm);
  if (!cavity) return fail("export-face", cavity.error().message);
  // The skin's vertices, then the cavity's; the skin's triangles, then the mouth's interior.
  const FaceFile file = faceFile(*mm, mm->mesh, &*cavity);
  w.parts = file.parts;
  if (Status st = writeMesh(o.out, file.mesh, w); !st)
    return fail("export-face", st.error().message);
  const Aabb box = boundingBox(mm->mesh.positions);
  std::cout << "wrote " << o.out << ": " << file.mesh.vertexCount() << " vertices, "
            << file.mesh.triangleCount() << " triangles (" << file.mouthTriangles
            << " of them the mouth's interior), " << mm->wrinkles.size() << " wrinkles, "
            << mm->points.size() << " characteristic points; size " << box.size().x << " x "
            << box.size().y << " x " << box.size().z << " mm\n";
  return kExitOk;
}

int runExportWrinkles(const FaceOpts& o) {
  Expected<MaskMesh> mm = buildFace(o);
  if (!mm) return fail("export-wrinkles", mm.error().message);
  if (Status st = writeFileAtomically(o.out, wrinklesJson(*mm).dump(1) + "\n"); !st)
    return fail("export-wrinkles", st.error().message);
  std::cout << "wrote " << o.out << ": " << mm->wrinkles.size() << " wrinkles, "
            << mm->points.size() << " points\n";
  return kExitOk;
}

}  // namespace

void addExportFaceCommand(CLI::App& app, CommandList& commands) {
  auto face = std::make_shared<FaceOpts>();
  CLI::App* sub = app.add_subcommand(
      "export-face",
      "Write the face's sprung mesh (the tessellated mask: the reference one, --mask or a "
      "--scene's) as .glb/.gltf/.obj/.ply/.off/.stl");
  addFaceOptions(sub, *face);
  commands.push_back({sub, [face] { return runExportFace(*face); }});

  auto wr = std::make_shared<FaceOpts>();
  CLI::App* sub2 = app.add_subcommand(
      "export-wrinkles",
      "Write every wrinkle as a 3D polyline, and the characteristic points, as JSON");
  addFaceOptions(sub2, *wr);
  commands.push_back({sub2, [wr] { return runExportWrinkles(*wr); }});
}

}  // namespace mimic::app
