#pragma once
// Private to mimic_render: a TriMesh's GPU buffers, kept across frames. upload() writes the
// vertex data into the existing buffers (growing them only when the vertex count grows) and
// rebuilds the index buffer only when the triangle list differs from the last one uploaded.

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "gl_objects.h"
#include "mimic/geometry/mesh.h"

namespace mimic::gl {

class GpuMesh {
 public:
  GpuMesh();

  // `linearColors`: empty (white) or one linear RGB colour per vertex.
  void upload(const TriMesh& mesh, const std::vector<glm::vec3>& linearColors);
  // Draws the uploaded triangles with the bound program.
  void draw() const;

  size_t indexUploads() const { return indexUploads_; }  // how often topology changed

 private:
  struct Attribute {
    Buffer buffer;
    size_t capacity = 0;  // in vec3
  };
  void uploadAttribute(Attribute& attribute, const std::vector<glm::vec3>& data);

  VertexArray vao_;
  Attribute positions_, normals_, colors_;
  Buffer indices_;
  std::vector<std::array<uint32_t, 3>> triangles_;  // what the index buffer holds
  bool hasColors_ = false;
  size_t indexUploads_ = 0;
};

}  // namespace mimic::gl
