#include "gpu_mesh.h"

#include <utility>

namespace mimic::gl {

namespace {

constexpr GLuint kPosition = 0, kNormal = 1, kColor = 2;  // mesh.vert.glsl's locations

}  // namespace

GpuMesh::GpuMesh() : vao_(makeVertexArray()) {
  positions_.buffer = makeBuffer();
  normals_.buffer = makeBuffer();
  colors_.buffer = makeBuffer();
  indices_ = makeBuffer();
  glBindVertexArray(vao_.get());
  const std::pair<GLuint, Attribute*> attributes[] = {
      {kPosition, &positions_}, {kNormal, &normals_}, {kColor, &colors_}};
  for (auto [location, attribute] : attributes) {
    glBindBuffer(GL_ARRAY_BUFFER, attribute->buffer.get());
    glVertexAttribPointer(location, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    glEnableVertexAttribArray(location);
  }
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, indices_.get());  // recorded in the VAO
  glBindVertexArray(0);
}

void GpuMesh::uploadAttribute(Attribute& attribute, const std::vector<glm::vec3>& data) {
  glBindBuffer(GL_ARRAY_BUFFER, attribute.buffer.get());
  const GLsizeiptr bytes = GLsizeiptr(data.size() * sizeof(glm::vec3));
  if (data.size() > attribute.capacity) {
    glBufferData(GL_ARRAY_BUFFER, bytes, data.data(), GL_DYNAMIC_DRAW);
    attribute.capacity = data.size();
  } else if (bytes > 0) {
    glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, data.data());
  }
}

void GpuMesh::upload(const TriMesh& mesh, const std::vector<glm::vec3>& linearColors) {
  uploadAttribute(positions_, mesh.positions);
  uploadAttribute(normals_, mesh.normals.empty()
                                ? computeVertexNormals(mesh.positions, mesh.triangles)
                                : mesh.normals);
  hasColors_ = !linearColors.empty();
  if (hasColors_) uploadAttribute(colors_, linearColors);
  if (mesh.triangles != triangles_) {
    constexpr size_t kTriangle = sizeof(std::array<uint32_t, 3>);
    glBindVertexArray(vao_.get());
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.triangles.size() * kTriangle),
                 mesh.triangles.empty() ? nullptr : mesh.triangles.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
    triangles_ = mesh.triangles;
    ++indexUploads_;
  }
}

void GpuMesh::draw() const {
  if (triangles_.empty()) return;
  glBindVertexArray(vao_.get());
  // Without vertex colours the colour attribute is a constant white (current-attribute state).
  if (hasColors_) {
    glEnableVertexAttribArray(kColor);
  } else {
    glDisableVertexAttribArray(kColor);
    glVertexAttrib3f(kColor, 1.0f, 1.0f, 1.0f);
  }
  glDrawElements(GL_TRIANGLES, GLsizei(triangles_.size() * 3), GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

}  // namespace mimic::gl
