#include "mimic/io/mesh_io.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <charconv>
#include <cmath>

#include <glm/geometric.hpp>

#include "mesh_io_detail.h"
#include "mimic/util/atomic_file.h"

namespace mimic {
namespace fs = std::filesystem;

namespace detail {

NumberError parseFloatToken(std::string_view t, float* value) {
  const size_t n = t.size();
  size_t i = 0;
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  std::string lower(t.substr(i));
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (lower.rfind("nan", 0) == 0 || lower.rfind("inf", 0) == 0) return NumberError::NonFinite;
  size_t digits = 0, nonZeroAt = std::string_view::npos, pointAt = std::string_view::npos;
  for (; i < n; ++i) {
    if (t[i] >= '0' && t[i] <= '9') {
      if (t[i] != '0' && nonZeroAt == std::string_view::npos) nonZeroAt = i;
      ++digits;
    } else if (t[i] == '.' && pointAt == std::string_view::npos) {
      pointAt = i;
    } else {
      break;
    }
  }
  if (digits == 0) return NumberError::Syntax;
  const size_t mantissaEnd = i;
  long long exponent = 0;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    bool negative = false;
    if (i < n && (t[i] == '+' || t[i] == '-')) negative = t[i++] == '-';
    size_t expDigits = 0;
    for (; i < n && t[i] >= '0' && t[i] <= '9'; ++i, ++expDigits)
      exponent = std::min<long long>(exponent * 10 + (t[i] - '0'), 1000000);
    if (expDigits == 0) return NumberError::Syntax;
    if (negative) exponent = -exponent;
  }
  if (i != n) return NumberError::Syntax;

  // float from_chars rounds correctly, as the strtof behind `istream >> float` does, so both
  // read the same bits.
  const char* begin = t.data() + (t[0] == '+' ? 1 : 0);
  float f = 0.0f;
  const auto [ptr, ec] = std::from_chars(begin, t.data() + n, f);
  if (ec == std::errc::result_out_of_range) {
    // Overflow cannot be read as a float; underflow reads as zero, as with istream.
    if (nonZeroAt != std::string_view::npos) {
      const size_t point = pointAt == std::string_view::npos ? mantissaEnd : pointAt;
      const long long magnitude =
          exponent + (nonZeroAt < point ? (long long)(point - nonZeroAt)
                                        : -(long long)(nonZeroAt - point) + 1);
      if (magnitude > 0) return NumberError::NonFinite;
    }
    f = t[0] == '-' ? -0.0f : 0.0f;
  } else if (ec != std::errc() || ptr != t.data() + n) {
    return NumberError::Syntax;
  }
  if (!std::isfinite(f)) return NumberError::NonFinite;
  *value = f;
  return NumberError::None;
}

bool parseIntToken(std::string_view t, long long* value) {
  size_t i = 0;
  const bool negative = !t.empty() && t[0] == '-';
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) ++i;
  if (i == t.size()) return false;
  for (size_t k = i; k < t.size(); ++k)
    if (t[k] < '0' || t[k] > '9') return false;
  unsigned long long magnitude = 0;
  const auto [ptr, ec] = std::from_chars(t.data() + i, t.data() + t.size(), magnitude);
  if (ec != std::errc() || ptr != t.data() + t.size()) return false;
  if (magnitude > 9223372036854775807ull) return false;
  *value = negative ? -(long long)magnitude : (long long)magnitude;
  return true;
}

std::vector<glm::vec3> robustVertexNormals(const std::vector<glm::vec3>& positions,
                                           const std::vector<std::array<uint32_t, 3>>& triangles) {
  std::vector<glm::dvec3> sums(positions.size(), glm::dvec3(0.0));
  for (const auto& t : triangles) {
    const glm::dvec3 a(positions[t[0]]), b(positions[t[1]]), c(positions[t[2]]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    for (uint32_t v : t) sums[v] += n;
  }
  std::vector<glm::vec3> normals(positions.size());
  for (size_t i = 0; i < sums.size(); ++i) normals[i] = unitOr(sums[i], glm::vec3(0, 0, 1));
  return normals;
}

glm::vec3 unitOr(const glm::dvec3& v, const glm::vec3& fallback) {
  // Scaling first keeps the squared length finite for any finite float input.
  const double scale = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (!(scale > 0.0) || !std::isfinite(scale)) return fallback;
  const glm::dvec3 u = v / scale;
  return glm::vec3(u / glm::length(u));
}

}  // namespace detail

namespace {

Status checkTexcoords(const TriMesh& mesh) {
  for (size_t i = 0; i < mesh.uvs.size(); ++i)
    if (!std::isfinite(mesh.uvs[i].x) || !std::isfinite(mesh.uvs[i].y))
      return Error{"texture coordinate " + std::to_string(i) + " is not finite"};
  return {};
}

Expected<MeshWithParts> readRaw(const std::string& bytes, MeshFormat format,
                                const MeshReadOptions& options) {
  using namespace detail;
  Expected<PreparedMesh> prepared = Error{};
  switch (format) {
    case MeshFormat::Obj:
      prepared = prepareObj(bytes);
      break;
    case MeshFormat::Off:
      prepared = prepareOff(bytes);
      break;
    case MeshFormat::Ply:
      prepared = preparePly(bytes);
      break;
    case MeshFormat::Stl:
      prepared = prepareStl(bytes);
      break;
    case MeshFormat::Gltf:
    case MeshFormat::Glb: {
      // A GLB named .gltf (or the reverse) is still read by what it is.
      const bool glb = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
      return readGltf(bytes, glb, options.resourceDirectory);
    }
  }
  if (!prepared) return prepared.error();
  Expected<TriMesh> mesh = readWithOpenMesh(*prepared, format);
  if (!mesh) return mesh.error();
  return MeshWithParts{std::move(*mesh), std::move(prepared->parts)};
}

// Unit normals for every vertex: the mesh's own where usable, computed ones elsewhere.
std::vector<glm::vec3> completeNormals(const TriMesh& mesh) {
  const std::vector<glm::vec3> computed =
      detail::robustVertexNormals(mesh.positions, mesh.triangles);
  if (mesh.normals.empty()) return computed;
  std::vector<glm::vec3> normals(mesh.normals.size());
  for (size_t i = 0; i < normals.size(); ++i)
    normals[i] = detail::unitOr(glm::dvec3(mesh.normals[i]), computed[i]);
  return normals;
}

bool isIdentifierChar(unsigned char c) {
  return std::isalnum(c) || c == '_' || c == '-';
}

bool isIdentifier(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), isIdentifierChar);
}

}  // namespace

namespace detail {

void finishReadParts(std::vector<MeshPart>* parts) {
  const bool named = std::any_of(parts->begin(), parts->end(),
                                 [](const MeshPart& p) { return !p.material.name.empty(); });
  std::erase_if(*parts, [named](const MeshPart& p) { return !named || p.triangleCount == 0; });
  for (size_t i = 0; i < parts->size(); ++i) {
    std::string& name = (*parts)[i].material.name;
    if (name.empty()) name = "default";
    for (char& c : name)
      if (!isIdentifierChar(static_cast<unsigned char>(c))) c = '_';
    const std::string base = name;
    auto taken = [&](const std::string& n) {
      return std::any_of(parts->begin(), parts->begin() + ptrdiff_t(i),
                         [&](const MeshPart& p) { return p.material.name == n; });
    };
    for (int k = 2; taken(name); ++k) name = base + "_" + std::to_string(k);
  }
}

Expected<std::string> groupObjFaces(const std::string& obj, const std::vector<MeshPart>& parts) {
  std::string out;
  out.reserve(obj.size() + 64 * parts.size());
  size_t part = 0, facesLeft = 0;
  size_t pos = 0;
  while (pos < obj.size()) {
    size_t end = obj.find('\n', pos);
    end = end == std::string::npos ? obj.size() : end + 1;
    if (obj.compare(pos, 2, "f ") == 0) {
      while (facesLeft == 0 && part < parts.size()) {
        facesLeft = parts[part].triangleCount;
        if (facesLeft) {
          const std::string& name = parts[part].material.name;
          out += "g " + name + "\nusemtl " + name + "\n";
        }
        ++part;
      }
      if (facesLeft == 0) return Error{"internal error: more OBJ faces than the parts hold"};
      --facesLeft;
    }
    out.append(obj, pos, end - pos);
    pos = end;
  }
  if (facesLeft != 0) return Error{"internal error: fewer OBJ faces than the parts hold"};
  return out;
}

}  // namespace detail

Status validateMeshParts(const std::vector<MeshPart>& parts, size_t triangles) {
  size_t total = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    const MeshMaterial& m = parts[i].material;
    const std::string where = "part " + std::to_string(i) + " ('" + m.name + "')";
    if (!isIdentifier(m.name))
      return Error{where + ": the material name must be letters, digits, '_' or '-'"};
    for (size_t j = 0; j < i; ++j)
      if (parts[j].material.name == m.name) return Error{where + ": the name is used twice"};
    for (int c = 0; c < 3; ++c)
      if (!(m.baseColor[c] >= 0.0f && m.baseColor[c] <= 1.0f))
        return Error{where + ": baseColor must be in [0, 1]"};
    if (!(m.roughness >= 0.0f && m.roughness <= 1.0f))
      return Error{where + ": roughness must be in [0, 1]"};
    if (!(m.metallic >= 0.0f && m.metallic <= 1.0f))
      return Error{where + ": metallic must be in [0, 1]"};
    total += parts[i].triangleCount;
  }
  if (!parts.empty() && total != triangles)
    return Error{"the parts hold " + std::to_string(total) + " triangles, the mesh has " +
                 std::to_string(triangles)};
  return {};
}

const char* meshFormatExtension(MeshFormat format) {
  switch (format) {
    case MeshFormat::Obj:
      return "obj";
    case MeshFormat::Ply:
      return "ply";
    case MeshFormat::Off:
      return "off";
    case MeshFormat::Stl:
      return "stl";
    case MeshFormat::Gltf:
      return "gltf";
    case MeshFormat::Glb:
      return "glb";
  }
  return "";
}

Expected<MeshFormat> meshFormatFromPath(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  for (MeshFormat f : {MeshFormat::Obj, MeshFormat::Ply, MeshFormat::Off, MeshFormat::Stl,
                       MeshFormat::Gltf, MeshFormat::Glb})
    if (ext == std::string(".") + meshFormatExtension(f)) return f;
  return Error{path.string() + ": unknown mesh format " +
               (ext.empty() ? std::string("(no extension)") : "'" + ext + "'") +
               "; Mimic reads and writes .obj, .ply, .off, .stl, .gltf and .glb"};
}

Expected<MeshWithParts> readMeshWithPartsFromBytes(const std::string& bytes, MeshFormat format,
                                                   const std::string& sourceName,
                                                   const MeshReadOptions& options) {
  if (bytes.empty()) return Error{sourceName + ": file is empty"};
  Expected<MeshWithParts> read = readRaw(bytes, format, options);
  if (!read) return withContext(read.error(), sourceName);
  Status st = checkMesh(read->mesh, MeshCheckOptions{options.requireManifold, false});
  if (st.ok()) st = checkTexcoords(read->mesh);
  if (!st.ok()) return withContext(st.error(), sourceName);
  detail::finishReadParts(&read->parts);
  assert(validateMeshParts(read->parts, read->mesh.triangleCount()).ok());
  return read;
}

Expected<TriMesh> readMeshFromBytes(const std::string& bytes, MeshFormat format,
                                    const std::string& sourceName, const MeshReadOptions& options) {
  Expected<MeshWithParts> read = readMeshWithPartsFromBytes(bytes, format, sourceName, options);
  if (!read) return read.error();
  return std::move(read->mesh);
}

Expected<TriMesh> readMesh(const fs::path& path, const MeshReadOptions& options) {
  Expected<MeshWithParts> read = readMeshWithParts(path, options);
  if (!read) return read.error();
  return std::move(read->mesh);
}

Expected<MeshWithParts> readMeshWithParts(const fs::path& path, const MeshReadOptions& options) {
  Expected<MeshFormat> format = meshFormatFromPath(path);
  if (!format) return format.error();
  Expected<std::string> bytes = readFile(path);
  if (!bytes) return bytes.error();
  MeshReadOptions resolved = options;
  if (resolved.resourceDirectory.empty()) {
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec);
    resolved.resourceDirectory = ec ? path.parent_path() : absolute.parent_path();
    if (resolved.resourceDirectory.empty()) resolved.resourceDirectory = ".";
  }
  return readMeshWithPartsFromBytes(*bytes, *format, path.string(), resolved);
}

Expected<std::string> writeMeshToBytes(const TriMesh& mesh, MeshFormat format,
                                       const std::string& sourceName,
                                       const MeshWriteOptions& options) {
  Status st = checkMesh(mesh, MeshCheckOptions{false, false});
  if (st.ok()) st = checkTexcoords(mesh);
  if (st.ok()) st = validateMeshParts(options.parts, mesh.triangleCount());
  if (!st.ok()) return withContext(st.error(), sourceName + ": cannot write mesh");
  TriMesh complete = mesh;
  complete.normals = completeNormals(mesh);
  Expected<std::string> bytes =
      format == MeshFormat::Gltf || format == MeshFormat::Glb
          ? detail::writeGltf(complete, format == MeshFormat::Glb, options.name, options.parts)
          : detail::writeWithOpenMesh(complete, format, options.binary);
  if (bytes && format == MeshFormat::Obj && !options.parts.empty())
    bytes = detail::groupObjFaces(*bytes, options.parts);
  if (!bytes) return withContext(bytes.error(), sourceName);
  return bytes;
}

Status writeMesh(const fs::path& path, const TriMesh& mesh, const MeshWriteOptions& options) {
  Expected<MeshFormat> format = meshFormatFromPath(path);
  if (!format) return format.error();
  Expected<std::string> bytes = writeMeshToBytes(mesh, *format, path.string(), options);
  if (!bytes) return bytes.error();
  return writeFileAtomically(path, *bytes);
}

}  // namespace mimic
