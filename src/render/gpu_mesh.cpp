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

void GpuMesh::upload(const TriMesh& mesh, const std::vector<glm::vec3>& linearColors,
                     const std::vector<std::array<uint32_t, 3>>& interior) {
  uploadAttribute(positions_, mesh.positions);
  uploadAttribute(normals_, mesh.normals.empty()
                                ? computeVertexNormals(mesh.positions, mesh.triangles)
                                : mesh.normals);
  hasColors_ = !linearColors.empty();
  if (hasColors_) uploadAttribute(colors_, linearColors);
  if (mesh.triangles != triangles_ || interior != interior_) {
    constexpr size_t kTriangle = sizeof(std::array<uint32_t, 3>);
    const size_t count = mesh.triangles.size() + interior.size();
    glBindVertexArray(vao_.get());
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(count * kTriangle), nullptr, GL_STATIC_DRAW);
    if (!mesh.triangles.empty())
      glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, GLsizeiptr(mesh.triangles.size() * kTriangle),
                      mesh.triangles.data());
    if (!interior.empty())
      glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, GLintptr(mesh.triangles.size() * kTriangle),
                      GLsizeiptr(interior.size() * kTriangle), interior.data());
    glBindVertexArray(0);
    triangles_ = mesh.triangles;
    interior_ = interior;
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

void GpuMesh::drawInterior() const {
  if (interior_.empty()) return;
  glBindVertexArray(vao_.get());
  glDisableVertexAttribArray(kColor);
  glVertexAttrib3f(kColor, 1.0f, 1.0f, 1.0f);
  const size_t offset = triangles_.size() * sizeof(triangles_[0]);
  glDrawElements(GL_TRIANGLES, GLsizei(interior_.size() * 3), GL_UNSIGNED_INT,
                 reinterpret_cast<const void*>(offset));
  glBindVertexArray(0);
}

}  // namespace mimic::gl
