// mimic info FILE [--json]: a summary of a mesh or a wrinkle mask.
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "command.h"
#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_io.h"

namespace mimic::app {
namespace {

using Json = nlohmann::json;

Json boxJson(const Aabb& b) {
  return {{"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}};
}

Json meshSummary(const TriMesh& m) {
  return {{"kind", "mesh"},
          {"vertices", m.vertexCount()},
          {"triangles", m.triangleCount()},
          {"has_normals", !m.normals.empty()},
          {"bounding_box", boxJson(boundingBox(m.positions))}};
}

Json maskSummary(const WrinkleMask& mask) {
  Json j = {{"kind", "wrinkle-mask"},
            {"name", mask.name},
            {"control_grid", {mask.grid.nu, mask.grid.nv}},
            {"patches", {mask.grid.patchesU(), mask.grid.patchesV()}},
            {"tension", mask.tension}};
  std::vector<glm::vec3> pts(mask.grid.points.begin(), mask.grid.points.end());
  j["bounding_box"] = boxJson(boundingBox(pts));
  Json ws = Json::array();
  for (const Wrinkle& w : mask.wrinkles)
    ws.push_back({{"id", w.id},
                  {"axis", w.axis == IsoAxis::U ? "u" : "v"},
                  {"line", w.line},
                  {"run", {w.from, w.to}},
                  {"kind", toString(w.kind)},
                  {"emphasis", w.emphasis},
                  {"actions", w.actions}});
  j["wrinkles"] = std::move(ws);
  Json ps = Json::object();
  for (const CharacteristicPoint& p : mask.points) {
    const glm::dvec3 x = pointPosition(mask, p);
    ps[p.id] = {{"uv", {p.uv.x, p.uv.y}}, {"position", {x.x, x.y, x.z}}};
  }
  j["points"] = std::move(ps);
  return j;
}

void printBox(const Json& b) {
  std::cout << "  bounding box: [" << b["min"][0] << ", " << b["min"][1] << ", " << b["min"][2]
            << "] .. [" << b["max"][0] << ", " << b["max"][1] << ", " << b["max"][2] << "] mm\n";
}

void printText(const std::string& file, const Json& j) {
  std::cout << file << ": " << j["kind"].get<std::string>() << "\n";
  if (j["kind"] == "mesh") {
    std::cout << "  vertices: " << j["vertices"] << "\n  triangles: " << j["triangles"]
              << "\n  normals: " << (j["has_normals"].get<bool>() ? "yes" : "no") << "\n";
    printBox(j["bounding_box"]);
    return;
  }
  std::cout << "  control grid: " << j["control_grid"][0] << " x " << j["control_grid"][1] << " ("
            << j["patches"][0] << " x " << j["patches"][1] << " patches), tension " << j["tension"]
            << "\n";
  printBox(j["bounding_box"]);
  std::cout << "  wrinkles (" << j["wrinkles"].size() << "):\n";
  for (const Json& w : j["wrinkles"])
    std::cout << "    " << w["id"].get<std::string>() << "  " << w["axis"].get<std::string>() << "="
              << w["line"] << " run " << w["run"][0] << ".." << w["run"][1] << "  "
              << w["kind"].get<std::string>() << "  emphasis " << w["emphasis"] << "\n";
  std::cout << "  characteristic points (" << j["points"].size() << "):\n";
  for (auto it = j["points"].begin(); it != j["points"].end(); ++it) {
    const Json& p = it.value()["position"];
    std::cout << "    " << it.key() << "  (" << p[0].get<double>() << ", " << p[1].get<double>()
              << ", " << p[2].get<double>() << ")\n";
  }
}

bool looksLikeMask(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".json";
}

}  // namespace

void addInfoCommand(CLI::App& app, CommandList& commands) {
  struct Opts {
    std::string file;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub =
      app.add_subcommand("info", "Summarise a mesh (OBJ, PLY, OFF, STL, glTF) or a wrinkle mask");
  sub->add_option("FILE", o->file, "mesh or mask file")->required();
  sub->add_flag("--json", o->json, "print JSON");
  commands.push_back({sub, [o]() -> int {
                        Json j;
                        if (looksLikeMask(o->file)) {
                          Expected<WrinkleMask> m = loadMask(o->file);
                          if (!m) return fail("info", m.error().message);
                          j = maskSummary(*m);
                        } else {
                          MeshReadOptions ro;
                          ro.requireManifold = false;  // info describes, it does not judge
                          Expected<TriMesh> m = readMesh(o->file, ro);
                          if (!m) return fail("info", m.error().message);
                          j = meshSummary(*m);
                        }
                        j["file"] = o->file;
                        if (o->json)
                          std::cout << j.dump(2) << "\n";
                        else
                          printText(o->file, j);
                        return kExitOk;
                      }});
}

}  // namespace mimic::app
