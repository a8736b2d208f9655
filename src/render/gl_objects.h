#pragma once
// Private to mimic_render: the GL headers (no loader: libOpenGL exports the core entry points,
// so GL_GLEXT_PROTOTYPES declares them) and move-only owners of GL object names.
// Every function here needs a current GL 3.3 core context.

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic::gl {

// Owns one GL object name; `Gen` makes it and `Delete` frees it (glGenBuffers, glDeleteBuffers
// and friends have one shape each).
template <void (*Gen)(GLsizei, GLuint*), void (*Delete)(GLsizei, const GLuint*)>
class Name {
 public:
  Name() = default;
  explicit Name(GLuint id) : id_(id) {}
  static Name make() {
    GLuint id = 0;
    Gen(1, &id);
    return Name(id);
  }
  Name(Name&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Name& operator=(Name&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  Name(const Name&) = delete;
  Name& operator=(const Name&) = delete;
  ~Name() { reset(); }

  GLuint get() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_) Delete(1, &id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

// Functions, not the GL entry points themselves, so that they can be template arguments
// whatever the GL headers declare them as.
inline void genBuffers(GLsizei n, GLuint* ids) {
  glGenBuffers(n, ids);
}
inline void genVertexArrays(GLsizei n, GLuint* ids) {
  glGenVertexArrays(n, ids);
}
inline void genTextures(GLsizei n, GLuint* ids) {
  glGenTextures(n, ids);
}
inline void genFramebuffers(GLsizei n, GLuint* ids) {
  glGenFramebuffers(n, ids);
}
inline void genRenderbuffers(GLsizei n, GLuint* ids) {
  glGenRenderbuffers(n, ids);
}
inline void deleteBuffers(GLsizei n, const GLuint* ids) {
  glDeleteBuffers(n, ids);
}
inline void deleteVertexArrays(GLsizei n, const GLuint* ids) {
  glDeleteVertexArrays(n, ids);
}
inline void deleteTextures(GLsizei n, const GLuint* ids) {
  glDeleteTextures(n, ids);
}
inline void deleteFramebuffers(GLsizei n, const GLuint* ids) {
  glDeleteFramebuffers(n, ids);
}
inline void deleteRenderbuffers(GLsizei n, const GLuint* ids) {
  glDeleteRenderbuffers(n, ids);
}

using Buffer = Name<genBuffers, deleteBuffers>;
using VertexArray = Name<genVertexArrays, deleteVertexArrays>;
using Texture = Name<genTextures, deleteTextures>;
using Framebuffer = Name<genFramebuffers, deleteFramebuffers>;
using Renderbuffer = Name<genRenderbuffers, deleteRenderbuffers>;

inline Buffer makeBuffer() {
  return Buffer::make();
}
inline VertexArray makeVertexArray() {
  return VertexArray::make();
}
inline Texture makeTexture() {
  return Texture::make();
}
inline Framebuffer makeFramebuffer() {
  return Framebuffer::make();
}
inline Renderbuffer makeRenderbuffer() {
  return Renderbuffer::make();
}

// A linked program. Uniform locations are looked up by name (a few per frame: cheap enough).
class Program {
 public:
  Program() = default;
  explicit Program(GLuint id) : id_(id) {}
  Program(Program&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Program& operator=(Program&& o) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  ~Program();

  GLuint get() const { return id_; }
  GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }

 private:
  GLuint id_ = 0;
};

struct ShaderStage {
  GLenum type;       // GL_VERTEX_SHADER, GL_GEOMETRY_SHADER, GL_FRAGMENT_SHADER
  std::string name;  // file name, for error messages
  std::string source;
};

// Compiles and links; an Error carries the file name and the driver's log.
Expected<Program> linkProgram(const std::string& label, const std::vector<ShaderStage>& stages);

// Error naming `what` if glGetError reports anything (draining the error queue).
Status checkError(const char* what);

// Error naming `what` unless the bound draw framebuffer is complete.
Status checkFramebuffer(const char* what);

// GL reads images bottom row first; Mimic's images are top row first.
template <class T>
void flipRows(std::vector<T>* pixels, size_t rowLength, size_t rows) {
  for (size_t top = 0, bottom = rows - 1; top < bottom; ++top, --bottom)
    std::swap_ranges(pixels->begin() + top * rowLength, pixels->begin() + (top + 1) * rowLength,
                     pixels->begin() + bottom * rowLength);
}

}  // namespace mimic::gl
