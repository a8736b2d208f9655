#pragma once
// Shared body of the mesh_*_fuzz targets: feeds the input to readMeshFromBytes as one format
// and checks the contract. A mesh that reads must pass checkMesh, its parts validateMeshParts,
// and survive a write/read round trip with the same triangle count (and, for OBJ and glTF, the
// same parts); a failure must be an Error naming the source.
// Anything else aborts, which libFuzzer reports as a finding.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mimic/io/mesh_io.h"

namespace mimic::fuzz {

[[noreturn]] inline void contractBroken(const char* what, const std::string& detail) {
  std::fprintf(stderr, "mesh fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

inline int readMeshInput(const uint8_t* data, size_t size, MeshFormat format) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string name = std::string("fuzz.") + meshFormatExtension(format);
  MeshReadOptions options;
  options.requireManifold = false;  // reach the deeper code as often as possible
  Expected<MeshWithParts> read = readMeshWithPartsFromBytes(bytes, format, name, options);
  if (!read) {
    if (read.error().message.rfind(name + ": ", 0) != 0)
      contractBroken("error does not start with the source name", read.error().message);
    return 0;
  }
  const TriMesh* mesh = &read->mesh;
  if (Status st = checkMesh(*mesh, MeshCheckOptions{false, false}); !st.ok())
    contractBroken("read a mesh that fails checkMesh", st.error().message);
  if (Status st = validateMeshParts(read->parts, mesh->triangleCount()); !st.ok())
    contractBroken("read parts that fail validateMeshParts", st.error().message);

  // glTF scales by 1000 on the way back in, which may overflow near FLT_MAX.
  for (const auto& p : mesh->positions)
    if (std::fabs(p.x) > 1e30f || std::fabs(p.y) > 1e30f || std::fabs(p.z) > 1e30f) return 0;
  MeshWriteOptions writeOptions;
  writeOptions.parts = read->parts;
  Expected<std::string> written = writeMeshToBytes(*mesh, format, name, writeOptions);
  if (!written) contractBroken("cannot write a mesh it read", written.error().message);
  Expected<MeshWithParts> again = readMeshWithPartsFromBytes(*written, format, name, options);
  if (!again) contractBroken("cannot read back what it wrote", again.error().message);
  if (again->mesh.triangleCount() != mesh->triangleCount())
    contractBroken("round trip changed the triangle count",
                   std::to_string(mesh->triangleCount()) + " -> " +
                       std::to_string(again->mesh.triangleCount()));
  // Formats with materials keep the parts' runs and names.
  const bool keepsParts =
      format == MeshFormat::Obj || format == MeshFormat::Gltf || format == MeshFormat::Glb;
  if (keepsParts) {
    bool same = again->parts.size() == read->parts.size();
    for (size_t i = 0; same && i < read->parts.size(); ++i)
      same = again->parts[i].triangleCount == read->parts[i].triangleCount &&
             again->parts[i].material.name == read->parts[i].material.name;
    if (!same)
      contractBroken("round trip changed the parts", std::to_string(read->parts.size()) + " -> " +
                                                         std::to_string(again->parts.size()));
  }
  return 0;
}

}  // namespace mimic::fuzz
