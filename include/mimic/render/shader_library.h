#pragma once
// ShaderLibrary: where the renderer's GLSL comes from, shared by the offscreen renderer and the
// interactive viewer so both draw with the same shaders.
//
// Contract: shaders are the files shaders/<name>.glsl of the source tree. They are read at run
// time from, in order: an explicit directory (ShaderLibrary::open(dir)); the directory in the
// environment variable MIMIC_SHADER_DIR; the source tree's shaders/ (the MIMIC_SHADER_DIR
// macro CMake defines) when it exists; else the copies embedded in the binary at build time, so
// an installed binary works anywhere. An explicit or environment directory is strict: a
// missing directory or file is an Error naming it, never a silent fall back.
//
// source() expands `#include "other.glsl"` lines (nested, up to 8 deep) and inserts
// `#define NAME 1` lines after the `#version` line, then `#line` directives so that compiler
// logs count lines of the named file (string 0) or of the n-th included file (string n).

#include <filesystem>
#include <string>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic {

class ShaderLibrary {
 public:
  // The default search described above.
  static Expected<ShaderLibrary> open();
  // Only `directory`; an Error if it is not a directory.
  static Expected<ShaderLibrary> open(const std::filesystem::path& directory);
  // Only the embedded copies.
  static ShaderLibrary embedded();

  // The expanded text of `name` (e.g. "mesh.frag.glsl"), or an Error naming the file.
  Expected<std::string> source(const std::string& name,
                               const std::vector<std::string>& defines = {}) const;

  // "directory /path/to/shaders" or "embedded", for messages.
  std::string origin() const;
  bool isEmbedded() const { return directory_.empty(); }

 private:
  explicit ShaderLibrary(std::filesystem::path directory) : directory_(std::move(directory)) {}
  Expected<std::string> raw(const std::string& name) const;
  Expected<std::string> expand(const std::string& name, int depth,
                               std::vector<std::string>* files) const;

  std::filesystem::path directory_;  // empty: embedded
};

// Names of the shaders embedded at build time, sorted.
std::vector<std::string> embeddedShaderNames();

}  // namespace mimic
