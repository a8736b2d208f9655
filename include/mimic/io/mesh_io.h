#pragma once
// Reading and writing triangle meshes: OBJ, PLY (ASCII and binary), OFF, STL (ASCII and binary)
// through OpenMesh, and glTF 2.0 (.gltf with embedded or external buffers, .glb) through
// tinygltf; chosen by the file's extension (case-insensitive).
//
// Reading. readMesh(path) = readFile(path) + readMeshFromBytes(bytes, format, path). The result
// passes checkMesh() (finite coordinates, indices in range, no repeated corner, manifold unless
// options say otherwise) and has finite texture coordinates; polygons are fan-triangulated.
// Per-corner OBJ normals and texture coordinates become per-vertex ones (the last corner that
// names a vertex wins); vertices that get none have their normal computed (area-weighted, as
// computeVertexNormals) and texture coordinate (0, 0). `normals` and `uvs` stay empty when the
// file has none. STL has no shared vertices: corners at the same position become one vertex,
// and a facet whose corners coincide is an error. glTF: every triangle primitive (TRIANGLES,
// TRIANGLE_STRIP, TRIANGLE_FAN) of every mesh reachable from the default scene (or of every
// mesh when the file has no scene) is merged into one TriMesh with node transforms applied
// (winding kept outward under mirroring); positions go from glTF's metres to millimetres.
// Every failure is an Error whose message starts with the path (or sourceName) and says what
// is wrong: missing file, directory, empty, unknown extension, truncated or garbled content,
// unsupported variant, no faces, non-finite coordinate, index out of range, non-manifold.
// Malformed input never crashes or hangs. OpenMesh's readers trust their input (they loop on
// declared counts, misread comments and colours, drop faces they cannot add), so Mimic parses
// each OBJ/OFF/PLY/STL file strictly first, hands OpenMesh the same numbers in the one layout
// it reads correctly, and checks that OpenMesh's counts, positions and faces match its own.
//
// Writing. writeMesh writes atomically (temporary file beside the target, then rename) and
// always includes per-vertex normals (computed when the mesh has none; normalised otherwise)
// and texture coordinates when the mesh has them (not STL, which cannot store them). Floats are
// written with enough digits (or as raw binary) to read back bit-identical, except glTF whose
// positions are divided by 1000 (millimetres to metres). The mesh must pass
// checkMesh(requireManifold = false); otherwise the Error names the path and the problem.
//
// Parts and materials. MeshWriteOptions::parts splits the triangle list into consecutive runs,
// each drawn with its own material (the face's skin, then the mouth's interior). glTF: one
// primitive per non-empty part, all of them on the same vertex accessors (so one set of
// vertices, in the mesh's order, and one set of morph targets), each with its own material
// (baseColorFactor, roughness, metallic, double-sided). OBJ: a `g NAME` and `usemtl NAME` line
// before each part's first face; no .mtl is written (writeMesh writes one file), so importers
// make an empty material of each name (Blender, Maya and three.js's OBJLoader do). PLY, OFF and
// STL have no materials: the triangles are written in order and parts change nothing. No parts:
// one primitive without a material, no groups (as before parts existed). The parts' counts
// must add up to the mesh's triangles and their names be distinct identifiers ([A-Za-z0-9_-]).
// The glTF reader joins the vertices of primitives that share their attribute accessors (as
// the writer's parts do), so a file with parts reads back as the mesh that was written.
// readMeshWithParts also returns the parts a file gives its triangles, in the mesh's triangle
// order: glTF, one run per primitive's material (consecutive primitives with the same material
// form one run; baseColorFactor back to sRGB, roughness and metallic factors clamped to
// [0, 1]; a primitive without a material gets glTF's default one, white, metallic 1,
// roughness 1); OBJ, one run per `usemtl` (names only: the .mtl is not read, so the colours
// are MeshMaterial's defaults). A file that gives no triangle a material (PLY, OFF, STL, OBJ
// without usemtl, glTF without materials) has no parts. Names are made to pass
// validateMeshParts, so what was read can be written again: characters outside
// [A-Za-z0-9_-] become '_', an unnamed material is `material_N` (glTF's index N) or `default`
// (no material), and a name met again in a later run gets `_2`, `_3`, ... So Mimic's own
// files read back with the parts that were written.
//
// Thread safety: OpenMesh's readers and writers are process-wide singletons with state, so
// Mimic serialises its calls into them; the functions below may be called from any thread.

#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mimic/geometry/mesh.h"
#include "mimic/util/expected.h"

namespace mimic {

enum class MeshFormat { Obj, Ply, Off, Stl, Gltf, Glb };

// Lower-case extension without the dot ("obj", ..., "glb").
const char* meshFormatExtension(MeshFormat format);

// Format from the extension, or an Error naming the path and the extensions Mimic knows.
Expected<MeshFormat> meshFormatFromPath(const std::filesystem::path& path);

struct MeshReadOptions {
  bool requireManifold = true;
  // Where a .gltf's external buffer URIs are resolved. Empty: readMesh uses the file's own
  // directory, readMeshFromBytes refuses external buffers (the bytes must be self-contained).
  std::filesystem::path resourceDirectory;
};

Expected<TriMesh> readMesh(const std::filesystem::path& path, const MeshReadOptions& options = {});

// Parses `bytes` as `format`. `sourceName` (usually the path) starts every error message.
Expected<TriMesh> readMeshFromBytes(const std::string& bytes, MeshFormat format,
                                    const std::string& sourceName,
                                    const MeshReadOptions& options = {});

// A material as mesh files carry it: glTF's metallic-roughness model.
struct MeshMaterial {
  std::string name;                       // the material's (and OBJ group's) name
  glm::vec3 baseColor{0.8f, 0.8f, 0.8f};  // sRGB display values in [0, 1] (glTF gets them linear)
  float roughness = 0.5f;                 // [0, 1]
  float metallic = 0.0f;                  // [0, 1]
};

// A run of consecutive triangles drawn with one material.
struct MeshPart {
  size_t triangleCount = 0;
  MeshMaterial material;
};

// Checks parts against a mesh of `triangles` triangles (see "Parts and materials" above).
Status validateMeshParts(const std::vector<MeshPart>& parts, size_t triangles);

// A mesh and the parts its file gives its triangles (empty: none; see "Parts and materials").
struct MeshWithParts {
  TriMesh mesh;
  std::vector<MeshPart> parts;  // passes validateMeshParts(parts, mesh.triangleCount())
};

// readMesh and readMeshFromBytes, keeping the file's parts.
Expected<MeshWithParts> readMeshWithParts(const std::filesystem::path& path,
                                          const MeshReadOptions& options = {});
Expected<MeshWithParts> readMeshWithPartsFromBytes(const std::string& bytes, MeshFormat format,
                                                   const std::string& sourceName,
                                                   const MeshReadOptions& options = {});

struct MeshWriteOptions {
  std::string name = "mimic_face";  // mesh/node name in formats that have one (glTF)
  bool binary = true;               // PLY and STL: binary rather than ASCII
  std::vector<MeshPart> parts;      // empty: one part without a material
};

Status writeMesh(const std::filesystem::path& path, const TriMesh& mesh,
                 const MeshWriteOptions& options = {});

// The bytes writeMesh would write; `sourceName` starts every error message.
Expected<std::string> writeMeshToBytes(const TriMesh& mesh, MeshFormat format,
                                       const std::string& sourceName,
                                       const MeshWriteOptions& options = {});

}  // namespace mimic
