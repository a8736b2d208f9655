#include "mimic/transfer/transfer_files.h"

#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "mimic/io/mesh_io.h"
#include "mimic/mask/mask_io.h"
#include "mimic/util/atomic_file.h"

namespace mimic {

namespace fs = std::filesystem;
using Json = nlohmann::json;

Expected<double> parseLengthUnits(const std::string& s, const std::string& what) {
  if (s == "mm") return 1.0;
  if (s == "cm") return 10.0;
  if (s == "m") return 1000.0;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || !(v > 0.0))
    return Error{what + ": '" + s + "' is not mm, cm, m or a positive number of mm per unit"};
  return v;
}

fs::path besideScene(const fs::path& scene, const std::string& suffix) {
  fs::path p = scene;
  p.replace_extension();
  p += suffix;
  return p;
}

Expected<TriMesh> readTransferFace(const fs::path& path, double mmPerUnit) {
  assert(mmPerUnit > 0.0);
  MeshReadOptions ro;
  ro.requireManifold = false;  // scans often have a few bad edges; the transfer does not care
  Expected<TriMesh> face = readMesh(path, ro);
  if (!face) return face.error();
  if (face->triangles.empty()) return Error{path.string() + ": the mesh has no triangles"};
  if (mmPerUnit != 1.0) {
    for (glm::vec3& p : face->positions) p *= float(mmPerUnit);
    face->normals.clear();
  }
  return face;
}

Status saveTransferState(const fs::path& path, const StoredTransferState& stored) {
  Json j = Json::parse(serializeTransferState(stored.state));
  if (!stored.referenceMask.empty())
    j["reference_mask"] =
        fs::absolute(stored.referenceMask)
            .lexically_normal()
            .lexically_relative(fs::absolute(path).parent_path().lexically_normal())
            .string();
  return writeFileAtomically(path, j.dump() + "\n");
}

Expected<StoredTransferState> loadTransferState(const fs::path& path) {
  Expected<std::string> text = readFile(path);
  if (!text) return text.error();
  Expected<TransferState> st = parseTransferState(*text, path.string());
  if (!st) return st.error();
  StoredTransferState out{std::move(*st), {}};
  const Json j = Json::parse(*text, nullptr, false);
  if (j.is_object() && j.contains("reference_mask")) {
    if (!j["reference_mask"].is_string())
      return Error{path.string() + ": /reference_mask: must be a string"};
    out.referenceMask =
        (path.parent_path() / j["reference_mask"].get<std::string>()).lexically_normal();
  }
  return out;
}

Expected<SceneFace> writeTransferScene(const fs::path& scenePath, Scene scene,
                                       const TransferSceneFiles& files) {
  assert(files.face && files.landmarks && files.mask && files.state);
  SceneFace face;
  face.mesh = files.faceFile.empty() ? besideScene(scenePath, ".face.ply") : files.faceFile;
  face.landmarks =
      files.landmarksFile.empty() ? besideScene(scenePath, ".landmarks.json") : files.landmarksFile;
  face.mask = besideScene(scenePath, ".mask.json");
  for (fs::path* p : {&face.mesh, &face.landmarks, &face.mask})
    *p = fs::absolute(*p).lexically_normal();
  if (files.faceFile.empty())
    if (Status st = writeMesh(face.mesh, *files.face); !st) return st.error();
  if (files.landmarksFile.empty())
    if (Status st = writeFileAtomically(face.landmarks, serializeLandmarks(*files.landmarks)); !st)
      return st.error();
  if (Status st = saveMask(face.mask, *files.mask); !st) return st.error();
  if (Status st = saveTransferState(besideScene(scenePath, ".transfer.json"), *files.state); !st)
    return st.error();
  scene.face = face;
  if (Status st = saveScene(scenePath, scene); !st) return st.error();
  return face;
}

}  // namespace mimic
