// mimic snapshot MESH --out FILE.png: one picture of a mesh from the offscreen renderer, with
// optional wrinkle polylines and characteristic points (the JSON `mimic export-wrinkles`
// writes: {"wrinkles": {"name": [[x, y, z], ...]}, "points": {"name": [x, y, z]}}). A file
// with parts (Mimic's skin and mouth interior) draws its first part as skin and the others
// with their own materials.
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "image_size.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mouth_cavity.h"
#include "mimic/util/atomic_file.h"
#include "mimic/util/json_reader.h"
#ifdef MIMIC_HAVE_RENDER
#include "mimic/render/offscreen_renderer.h"
#include "mimic/render/png_io.h"
#endif

namespace mimic::app {
namespace {

constexpr const char* kName = "snapshot";

struct SnapshotOpts {
  std::string mesh, out, size = "1024x1024", lines, markers;
  float yaw = 0.0f, pitch = 0.0f, fov = 30.0f;
  float lineWidth = 2.5f, markerRadius = 4.0f;
  int samples = 4;
  bool wireframe = false;
};

#ifdef MIMIC_HAVE_RENDER

using Json = nlohmann::json;

// The object under `key` of a JSON file, or an Error naming the file.
Expected<Json> readSection(const std::string& path, const char* key, JsonReader* reader) {
  Expected<std::string> text = readFile(path);
  if (!text) return text.error();
  Expected<Json> json = reader->parse(*text);
  if (!json) return json.error();
  if (!json->is_object()) return Error{path + ": the top level must be a JSON object"};
  const Json* section = reader->object(*json, "", key);
  if (!section) return reader->summary();
  return *section;
}

glm::vec3 toVec3(const double v[3]) {
  return glm::vec3(float(v[0]), float(v[1]), float(v[2]));
}

// Polylines, coloured from the palette in the names' sorted order (nlohmann's objects are
// sorted maps), so a wrinkle keeps its colour from run to run.
Expected<std::vector<Polyline>> readLines(const std::string& path, float width) {
  JsonReader reader(path);
  Expected<Json> wrinkles = readSection(path, "wrinkles", &reader);
  if (!wrinkles) return wrinkles.error();
  std::vector<Polyline> lines;
  size_t index = 0;
  for (auto it = wrinkles->begin(); it != wrinkles->end(); ++it, ++index) {
    const std::string at = JsonReader::path("/wrinkles", it.key());
    if (!it->is_array()) {
      reader.fail(at, "must be an array of [x, y, z] points");
      continue;
    }
    Polyline line;
    line.color = paletteColor(index);
    line.widthPixels = width;
    for (size_t k = 0; k < it->size(); ++k) {
      double v[3];
      if (reader.vector((*it)[k], JsonReader::path(at, k), 3, v)) line.points.push_back(toVec3(v));
    }
    lines.push_back(std::move(line));
  }
  if (!reader.ok()) return reader.summary();
  return lines;
}

Expected<std::vector<Marker>> readMarkers(const std::string& path, float radius) {
  JsonReader reader(path);
  Expected<Json> points = readSection(path, "points", &reader);
  if (!points) return points.error();
  std::vector<Marker> markers;
  for (auto it = points->begin(); it != points->end(); ++it) {
    double v[3];
    if (reader.vector(*it, JsonReader::path("/points", it.key()), 3, v))
      markers.push_back({toVec3(v), {1.0f, 0.85f, 0.1f}, radius});
  }
  if (!reader.ok()) return reader.summary();
  return markers;
}

// A file's material as the renderer draws an interior: diffuse with a dielectric sheen (the
// shading model has no metals, so metallic only takes the sheen away).
SkinMaterial drawnMaterial(const MeshMaterial& m) {
  return {m.baseColor, 0.0f, std::clamp(m.roughness, 0.05f, 1.0f), 0.5f * (1.0f - m.metallic)};
}

// Splits a mesh file's parts for drawing: the first part stays the mesh, drawn as skin; each
// other part becomes an interior on the same vertices with its file's material. OBJ carries
// only the materials' names (Mimic writes no .mtl), so Mimic's own mouth gets its material by
// name there.
std::vector<InteriorSurface> splitParts(TriMesh* mesh, const std::vector<MeshPart>& parts,
                                        bool namesOnly) {
  std::vector<InteriorSurface> out;
  if (parts.size() < 2) return out;
  size_t first = parts[0].triangleCount;
  for (size_t i = 1; i < parts.size(); ++i) {
    MeshMaterial m = parts[i].material;
    if (namesOnly && m.name == kMouthInteriorMaterialName) m = mouthInteriorMeshMaterial();
    InteriorSurface in;
    in.material = drawnMaterial(m);
    const auto begin = mesh->triangles.begin() + ptrdiff_t(first);
    in.triangles.assign(begin, begin + ptrdiff_t(parts[i].triangleCount));
    first += parts[i].triangleCount;
    out.push_back(std::move(in));
  }
  mesh->triangles.resize(parts[0].triangleCount);
  return out;
}

int runSnapshot(const SnapshotOpts& o) {
  const std::optional<std::pair<int, int>> size = parseImageSize(o.size);
  if (!size)
    return fail(kName, "--size: expected WIDTHxHEIGHT in 1..16384, got '" + o.size + "'",
                kExitUsage);
  FramingOptions framing;
  framing.yawDegrees = o.yaw;
  framing.pitchDegrees = o.pitch;
  framing.fovYDegrees = o.fov;
  if (std::string why; !framing.validate(&why)) return fail(kName, why, kExitUsage);

  MeshReadOptions readOptions;
  readOptions.requireManifold = false;  // a picture of anything that has triangles
  Expected<MeshWithParts> file = readMeshWithParts(o.mesh, readOptions);
  if (!file) return fail(kName, file.error().message);
  TriMesh* mesh = &file->mesh;
  const size_t triangles = mesh->triangleCount();
  if (triangles == 0) return fail(kName, o.mesh + ": the mesh has no triangles");
  const Expected<MeshFormat> format = meshFormatFromPath(o.mesh);
  const std::vector<InteriorSurface> others =
      splitParts(mesh, file->parts, format && *format == MeshFormat::Obj);

  RenderScene scene;
  scene.mesh = mesh;
  scene.interiors = others;
  scene.wireframe = o.wireframe;
  if (!o.lines.empty()) {
    Expected<std::vector<Polyline>> lines = readLines(o.lines, o.lineWidth);
    if (!lines) return fail(kName, lines.error().message);
    scene.lines = std::move(*lines);
  }
  if (!o.markers.empty()) {
    Expected<std::vector<Marker>> markers = readMarkers(o.markers, o.markerRadius);
    if (!markers) return fail(kName, markers.error().message);
    scene.markers = std::move(*markers);
  }
  const auto [width, height] = *size;
  scene.camera = frameBox(boundingBox(mesh->positions), float(width) / float(height), framing);

  RenderOptions renderOptions;
  renderOptions.samples = o.samples;
  Expected<std::unique_ptr<OffscreenRenderer>> renderer =
      OffscreenRenderer::create(width, height, renderOptions);
  if (!renderer) return fail(kName, "cannot render: " + renderer.error().message);
  Expected<RenderResult> image = (*renderer)->render(scene);
  if (!image) return fail(kName, "cannot render " + o.mesh + ": " + image.error().message);
  if (Status st = writePng(o.out, image->width, image->height, image->rgba); !st)
    return fail(kName, st.error().message);
  std::cout << o.out << ": " << width << "x" << height << ", " << triangles << " triangles"
            << (others.empty() ? "" : " in " + std::to_string(others.size() + 1) + " parts") << ", "
            << scene.lines.size() << " lines, " << scene.markers.size() << " markers ("
            << (*renderer)->context().glRenderer() << ")\n";
  return kExitOk;
}

#else

int runSnapshot(const SnapshotOpts&) {
  return fail(kName, "this mimic was built without the renderer (MIMIC_BUILD_RENDER=OFF)");
}

#endif

}  // namespace

void addSnapshotCommand(CLI::App& app, CommandList& commands) {
  auto o = std::make_shared<SnapshotOpts>();
  CLI::App* sub = app.add_subcommand(
      kName, "Render a mesh to a PNG (headless OpenGL), optionally with wrinkle lines and points");
  sub->add_option("MESH", o->mesh, "mesh file (OBJ, PLY, OFF, STL, glTF/GLB)")->required();
  sub->add_option("--out", o->out, "PNG file to write")->required();
  sub->add_option("--size", o->size, "image size WIDTHxHEIGHT (default 1024x1024)");
  sub->add_option("--lines", o->lines, "JSON with {\"wrinkles\": {name: [[x,y,z], ...]}}");
  sub->add_option("--markers", o->markers, "JSON with {\"points\": {name: [x,y,z]}}");
  sub->add_option("--yaw", o->yaw, "degrees around +Y; 0 = front, 90 = from the subject's left");
  sub->add_option("--pitch", o->pitch, "degrees above (+) or below (-) the front, in [-90, 90]");
  sub->add_option("--fov", o->fov, "vertical field of view, degrees (default 30)");
  sub->add_option("--line-width", o->lineWidth, "line width in pixels (default 2.5)")
      ->check(CLI::Range(0.1f, 100.0f));
  sub->add_option("--marker-radius", o->markerRadius, "marker radius in pixels (default 4)")
      ->check(CLI::Range(0.5f, 100.0f));
  sub->add_option("--samples", o->samples, "multisample anti-aliasing samples (default 4)")
      ->check(CLI::Range(1, 16));
  sub->add_flag("--wireframe", o->wireframe, "draw the triangle edges over the surface");
  commands.push_back({sub, [o]() -> int { return runSnapshot(*o); }});
}

}  // namespace mimic::app
