#pragma once
// Reading and writing triangle meshes: OBJ, PLY, OFF, STL (through OpenMesh) and glTF 2.0 /
// GLB (through tinygltf), chosen by the file's extension (case-insensitive).
//
// Contract: readMesh returns a mesh that passes checkMesh() (finite coordinates, indices in
// range, manifold unless options say otherwise), triangulating polygons; or an Error whose
// message starts with the path and says what is wrong (missing, empty, truncated, unknown
// format, NaN, index out of range, non-manifold). It never crashes on malformed input.
// writeMesh writes atomically (temporary file, then rename) and includes normals (computed if
// the mesh has none).

#include <filesystem>
#include <string>

#include "mimic/geometry/mesh.h"
#include "mimic/util/expected.h"

namespace mimic {

enum class MeshFormat { Obj, Ply, Off, Stl, Gltf, Glb };

// Format from the extension, or an Error naming the path and the extensions Mimic knows.
Expected<MeshFormat> meshFormatFromPath(const std::filesystem::path& path);

struct MeshReadOptions {
  bool requireManifold = true;
};

Expected<TriMesh> readMesh(const std::filesystem::path& path, const MeshReadOptions& options = {});

struct MeshWriteOptions {
  std::string name = "mimic_face";  // mesh/node name in formats that have one
  bool binary = true;               // PLY and STL: binary rather than ASCII
};

Status writeMesh(const std::filesystem::path& path, const TriMesh& mesh,
                 const MeshWriteOptions& options = {});

}  // namespace mimic
