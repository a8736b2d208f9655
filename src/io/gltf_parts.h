#pragma once
// Private to mimic_core's glTF writers (mesh_io_gltf.cpp, gltf_animation.cpp): a mesh's parts
// (MeshWriteOptions::parts) as primitives with their own materials on shared accessors.

#include <cstddef>
#include <vector>

#include <tiny_gltf.h>

#include "mimic/io/mesh_io.h"

namespace mimic::detail {

// Appends to `mesh` one primitive per non-empty part, or one primitive without a material for
// every triangle when `parts` is empty: each a copy of `shared` (its attributes and morph
// targets, so every primitive uses the same vertices) whose indices are the part's run of
// `indexView`, a bufferView of `triangles` UNSIGNED_INT triangles. The parts' materials are
// added to the model. `parts` must pass validateMeshParts.
void addPartPrimitives(tinygltf::Model* model, const tinygltf::Primitive& shared, int indexView,
                       size_t triangles, const std::vector<MeshPart>& parts, tinygltf::Mesh* mesh);

}  // namespace mimic::detail
