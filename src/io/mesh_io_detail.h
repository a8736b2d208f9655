#pragma once
// Internals of mesh_io: the per-library readers and writers behind readMeshFromBytes and
// writeMeshToBytes. Errors returned from here carry no source name; mesh_io.cpp prefixes it.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/geometry/mesh.h"
#include "mimic/io/mesh_io.h"
#include "mimic/util/expected.h"

namespace mimic::detail {

// What Mimic's own strict parse of a file found, and the canonical bytes OpenMesh gets: the
// same numbers (as the file's own text, or the same binary body), laid out the one way
// OpenMesh's reader handles correctly (no comments, materials, colours or line wrapping it
// would misread).
struct PreparedMesh {
  std::string bytes;
  bool binary = false;     // STL: binary body
  size_t vertexCount = 0;  // what OpenMesh must report (STL: unknown, merged by position)
  bool vertexCountKnown = true;
  size_t faceCount = 0;  // polygons OpenMesh must report
  // Mimic's own reading of the same numbers, which OpenMesh's result must match exactly:
  // positions in file order (STL: the three corners of every facet) and a hash of every
  // polygon's corner indices (not STL).
  std::vector<glm::vec3> positions;
  uint64_t polygonHash = kPolygonHashSeed;
  // OBJ: the `usemtl` runs, counted in the triangles the polygons fan into (a run before any
  // usemtl has an empty name). Empty when the file names no material.
  std::vector<MeshPart> parts;

  static constexpr uint64_t kPolygonHashSeed = 14695981039346656037ull;
};

// FNV-1a over the corner count and corners of each polygon in turn.
inline void hashPolygon(uint64_t* hash, const uint32_t* corners, size_t count) {
  auto mix = [hash](uint64_t v) {
    for (int k = 0; k < 8; ++k, v >>= 8) *hash = (*hash ^ (v & 0xFF)) * 1099511628211ull;
  };
  mix(count);
  for (size_t i = 0; i < count; ++i) mix(corners[i]);
}

Expected<PreparedMesh> prepareObj(std::string_view bytes);
Expected<PreparedMesh> prepareOff(std::string_view bytes);
Expected<PreparedMesh> preparePly(std::string_view bytes);
Expected<PreparedMesh> prepareStl(std::string_view bytes);

// Runs OpenMesh's reader for `format` on prepared bytes. The mesh is raw: polygons
// triangulated, attributes completed, not yet checked.
Expected<TriMesh> readWithOpenMesh(const PreparedMesh& prepared, MeshFormat format);

// Encodes a checked mesh with complete normals through OpenMesh's writer for `format`.
Expected<std::string> writeWithOpenMesh(const TriMesh& mesh, MeshFormat format, bool binary);

// Read parts as readMeshWithParts returns them: no parts when none has a name (no triangle
// had a material in the file), names made identifiers and distinct, empty runs dropped.
void finishReadParts(std::vector<MeshPart>* parts);

// OpenMesh's OBJ text with a `g NAME` / `usemtl NAME` pair before each part's first face.
Expected<std::string> groupObjFaces(const std::string& obj, const std::vector<MeshPart>& parts);

// Area-weighted unit vertex normals like computeVertexNormals, but summed in double so that
// huge (finite) coordinates cannot overflow into NaN; +Z where a vertex has no area.
std::vector<glm::vec3> robustVertexNormals(const std::vector<glm::vec3>& positions,
                                           const std::vector<std::array<uint32_t, 3>>& triangles);

// v normalised, or `fallback` when v is zero or not finite.
glm::vec3 unitOr(const glm::dvec3& v, const glm::vec3& fallback);

// glTF 2.0: `binary` selects GLB. `resourceDirectory` empty refuses external URIs. The parts
// are as read (names not yet made valid: finishReadParts).
Expected<MeshWithParts> readGltf(std::string_view bytes, bool binary,
                                 const std::filesystem::path& resourceDirectory);
Expected<std::string> writeGltf(const TriMesh& mesh, bool binary, const std::string& name,
                                const std::vector<MeshPart>& parts);

// Strict number syntax shared by the text parsers: what `std::istream >> float` accepts
// completely (decimal, optional sign, fraction and exponent; no hex, nan or inf).
enum class NumberError { None, Syntax, NonFinite };
NumberError parseFloatToken(std::string_view token, float* value);
// Decimal integer with optional '-' (and '+'); false on syntax or if outside int64.
bool parseIntToken(std::string_view token, long long* value);

}  // namespace mimic::detail
