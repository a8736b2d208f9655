// glTF 2.0 (.gltf, .glb) through tinygltf. tinygltf parses the JSON and buffers; Mimic checks
// every index it follows (accessor, buffer view, buffer, node, mesh) and every byte range it
// reads, since tinygltf leaves those to the caller.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include <tiny_gltf.h>

#include "gltf_parts.h"
#include "mesh_io_detail.h"

namespace mimic::detail {
namespace {

namespace tg = tinygltf;

constexpr double kMillimetresPerMetre = 1000.0;

// ----------------------------------------------------------------------------- reading

// Mimic ignores images; tinygltf would otherwise decode every embedded texture.
bool ignoreImage(tg::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
                 int, void*) {
  return true;
}

struct FsPolicy {
  bool allowFiles = false;
};

bool fileExists(const std::string& path, void* user) {
  if (!static_cast<FsPolicy*>(user)->allowFiles) return false;
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

std::string expandNothing(const std::string& path, void*) {
  return path;
}

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user) {
  if (!static_cast<FsPolicy*>(user)->allowFiles) {
    if (err) *err += "external file '" + path + "' refused: the data must be self-contained; ";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (err) *err += "cannot open external file '" + path + "'; ";
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}

bool writeNothing(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing files is disabled while reading";
  return false;
}

std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.size() > 400 ? s.substr(0, 400) + "..." : s;
}

// A validated accessor: `count` elements of `components` values each, `stride` bytes apart.
struct AccessorView {
  const unsigned char* data = nullptr;
  size_t count = 0;
  size_t stride = 0;
  int componentType = 0;
  int components = 0;
  bool normalized = false;
};

Expected<AccessorView> viewAccessor(const tg::Model& model, int index, const std::string& what) {
  if (index < 0 || static_cast<size_t>(index) >= model.accessors.size())
    return Error{what + " names accessor " + std::to_string(index) + ", which does not exist"};
  const tg::Accessor& a = model.accessors[index];
  const std::string name = what + " (accessor " + std::to_string(index) + ")";
  if (a.sparse.isSparse) return Error{name + " is sparse, which Mimic does not support"};
  const int compSize = tg::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  const int comps = tg::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  if (compSize <= 0 || comps <= 0) return Error{name + " has an unknown component type or type"};
  AccessorView v;
  v.count = a.count;
  v.componentType = a.componentType;
  v.components = comps;
  v.normalized = a.normalized;
  v.stride = size_t(compSize) * size_t(comps);
  if (a.count == 0) return v;
  if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model.bufferViews.size())
    return Error{name + " has no valid bufferView"};
  const tg::BufferView& bv = model.bufferViews[a.bufferView];
  if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= model.buffers.size())
    return Error{name + ": its bufferView names buffer " + std::to_string(bv.buffer) +
                 ", which does not exist"};
  const std::vector<unsigned char>& buffer = model.buffers[bv.buffer].data;
  const size_t elem = v.stride;
  if (bv.byteStride != 0) {
    if (bv.byteStride < elem) return Error{name + ": byteStride is smaller than one element"};
    v.stride = bv.byteStride;
  }
  if (bv.byteOffset > buffer.size() || bv.byteLength > buffer.size() - bv.byteOffset)
    return Error{name + ": its bufferView runs past the end of its buffer (truncated?)"};
  // a.byteOffset + (count - 1) * stride + elem <= bv.byteLength, without overflow.
  if (a.byteOffset > bv.byteLength || elem > bv.byteLength - a.byteOffset ||
      (a.count - 1) > (bv.byteLength - a.byteOffset - elem) / v.stride)
    return Error{name + " reads past the end of its bufferView (truncated?)"};
  v.data = buffer.data() + bv.byteOffset + a.byteOffset;
  return v;
}

double readComponent(const AccessorView& v, size_t element, int component) {
  const unsigned char* p = v.data + element * v.stride;
  switch (v.componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p + 4 * component, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      const double x = p[component];
      return v.normalized ? x / 255.0 : x;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double x = static_cast<int8_t>(p[component]);
      return v.normalized ? std::max(x / 127.0, -1.0) : x;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t x;
      std::memcpy(&x, p + 2 * component, 2);
      return v.normalized ? x / 65535.0 : x;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t x;
      std::memcpy(&x, p + 2 * component, 2);
      return v.normalized ? std::max(x / 32767.0, -1.0) : double(x);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t x;
      std::memcpy(&x, p + 4 * component, 4);
      return x;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t x;
      std::memcpy(&x, p + 4 * component, 4);
      return x;
    }
    default:
      return 0.0;  // DOUBLE is not a glTF 2.0 component type; viewAccessor's callers refuse it
  }
}

bool isIntegerType(int t) {
  return t == TINYGLTF_COMPONENT_TYPE_BYTE || t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
         t == TINYGLTF_COMPONENT_TYPE_SHORT || t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
         t == TINYGLTF_COMPONENT_TYPE_INT || t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

// Accumulates primitives into one TriMesh.
struct MeshBuilder {
  TriMesh mesh;
  std::vector<char> hasNormal, hasUv;
  size_t skippedPrimitives = 0;
  std::vector<MeshPart> parts;
  std::vector<int> partMaterial;  // each part's material index (-1: none)
};

// The primitives of one mesh instance (one node) that name the same attribute accessors share
// their vertices (a mesh split by material, as Mimic writes its parts): the first one's base.
using SharedVertices = std::map<std::map<std::string, int>, size_t>;

Expected<AccessorView> attribute(const tg::Model& model, const tg::Primitive& prim,
                                 const char* name, const std::string& where, bool* present) {
  const auto it = prim.attributes.find(name);
  *present = it != prim.attributes.end();
  if (!*present) return AccessorView{};
  return viewAccessor(model, it->second, where + " " + name);
}

double linearToSrgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

double unitFactor(double v) {
  return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 1.0;
}

// glTF's material `index` as a MeshMaterial; -1 is glTF's default material (white, metallic
// 1, roughness 1) with no name.
MeshMaterial meshMaterial(const tg::Model& model, int index) {
  MeshMaterial out{"", glm::vec3(1.0f), 1.0f, 1.0f};
  if (index < 0) return out;
  const tg::Material& m = model.materials[size_t(index)];
  out.name = m.name.empty() ? "material_" + std::to_string(index) : m.name;
  const std::vector<double>& c = m.pbrMetallicRoughness.baseColorFactor;
  for (int k = 0; k < 3 && size_t(k) < c.size(); ++k)
    out.baseColor[k] = float(linearToSrgb(std::isfinite(c[size_t(k)]) ? c[size_t(k)] : 1.0));
  out.roughness = float(unitFactor(m.pbrMetallicRoughness.roughnessFactor));
  out.metallic = float(unitFactor(m.pbrMetallicRoughness.metallicFactor));
  return out;
}

// Counts the triangles a primitive added in the run of its material.
void addToParts(const tg::Model& model, int material, size_t triangles, MeshBuilder* out) {
  if (triangles == 0) return;
  if (out->parts.empty() || out->partMaterial.back() != material) {
    out->parts.push_back({0, meshMaterial(model, material)});
    out->partMaterial.push_back(material);
  }
  out->parts.back().triangleCount += triangles;
}

Status addPrimitive(const tg::Model& model, const tg::Primitive& prim, const glm::dmat4& world,
                    const std::string& where, SharedVertices* shared, MeshBuilder* out) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    ++out->skippedPrimitives;  // points and lines are not surface
    return {};
  }
  bool present = false;
  Expected<AccessorView> pos = attribute(model, prim, "POSITION", where, &present);
  if (!pos) return pos.error();
  if (!present) return Error{where + " has no POSITION attribute"};
  if (pos->components != 3 || pos->componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    return Error{where + " POSITION must be VEC3 of FLOAT"};
  const size_t nv = pos->count;
  bool hasNormals = false, hasUvs = false;
  Expected<AccessorView> nrm = attribute(model, prim, "NORMAL", where, &hasNormals);
  if (!nrm) return nrm.error();
  if (hasNormals && (nrm->components != 3 || nrm->componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ||
                     nrm->count != nv))
    return Error{where + " NORMAL must be VEC3 of FLOAT with one entry per position"};
  Expected<AccessorView> uv = attribute(model, prim, "TEXCOORD_0", where, &hasUvs);
  if (!uv) return uv.error();
  if (hasUvs &&
      (uv->components != 2 || uv->count != nv ||
       !(uv->componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
         (uv->normalized && (uv->componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                             uv->componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)))))
    return Error{where +
                 " TEXCOORD_0 must be VEC2 of FLOAT (or normalised unsigned byte/short) "
                 "with one entry per position"};

  if (prim.material < -1 || prim.material >= int(model.materials.size()))
    return Error{where + " names material " + std::to_string(prim.material) + ", but there are " +
                 std::to_string(model.materials.size()) + " materials"};

  std::vector<uint32_t> indices;
  if (prim.indices >= 0) {
    Expected<AccessorView> idx = viewAccessor(model, prim.indices, where + " indices");
    if (!idx) return idx.error();
    if (idx->components != 1 || !isIntegerType(idx->componentType))
      return Error{where + " indices must be SCALAR integers"};
    indices.resize(idx->count);
    for (size_t i = 0; i < idx->count; ++i) {
      const double v = readComponent(*idx, i, 0);
      if (v < 0 || v >= double(nv))
        return Error{where + " index " + std::to_string(i) + " is " +
                     std::to_string(static_cast<long long>(v)) + ", but there are only " +
                     std::to_string(nv) + " positions (index out of range)"};
      indices[i] = static_cast<uint32_t>(v);
    }
  } else {
    indices.resize(nv);
    for (size_t i = 0; i < nv; ++i) indices[i] = static_cast<uint32_t>(i);
  }

  const auto [known, fresh] = shared->try_emplace(prim.attributes, out->mesh.positions.size());
  const size_t base = known->second;
  if (base + nv > size_t(UINT32_MAX)) return Error{"more than 2^32 vertices in total"};
  const glm::dmat3 linear(world);
  const glm::dmat3 normalMatrix = glm::inverseTranspose(linear);
  const bool flip = glm::determinant(linear) < 0.0;
  for (size_t i = 0; fresh && i < nv; ++i) {
    const glm::dvec4 p(readComponent(*pos, i, 0), readComponent(*pos, i, 1),
                       readComponent(*pos, i, 2), 1.0);
    out->mesh.positions.push_back(glm::vec3(glm::dvec3(world * p) * kMillimetresPerMetre));
    glm::vec3 n(0.0f);
    if (hasNormals) {
      const glm::dvec3 m =
          normalMatrix * glm::dvec3(readComponent(*nrm, i, 0), readComponent(*nrm, i, 1),
                                    readComponent(*nrm, i, 2));
      n = unitOr(m, glm::vec3(0.0f));
    }
    out->mesh.normals.push_back(n);
    out->hasNormal.push_back(hasNormals);
    out->mesh.uvs.push_back(hasUvs ? glm::vec2(readComponent(*uv, i, 0), readComponent(*uv, i, 1))
                                   : glm::vec2(0.0f));
    out->hasUv.push_back(hasUvs);
  }

  auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (flip) std::swap(b, c);
    out->mesh.triangles.push_back({uint32_t(base + a), uint32_t(base + b), uint32_t(base + c)});
  };
  const size_t trianglesBefore = out->mesh.triangles.size();
  const size_t n = indices.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0)
      return Error{where + " has " + std::to_string(n) + " indices, not a multiple of 3"};
    for (size_t i = 0; i < n; i += 3) emit(indices[i], indices[i + 1], indices[i + 2]);
  } else {
    // Strips and fans use repeated indices to stitch; those zero-area triangles carry nothing.
    for (size_t i = 0; i + 2 < n; ++i) {
      uint32_t a, b, c;
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        a = indices[i];
        b = indices[i + 1 + i % 2];
        c = indices[i + 2 - i % 2];
      } else {
        a = indices[i + 1];
        b = indices[i + 2];
        c = indices[0];
      }
      if (a != b && b != c && a != c) emit(a, b, c);
    }
  }
  addToParts(model, prim.material, out->mesh.triangles.size() - trianglesBefore, out);
  return {};
}

Status addMesh(const tg::Model& model, int meshIndex, const glm::dmat4& world, MeshBuilder* out) {
  if (meshIndex < 0 || static_cast<size_t>(meshIndex) >= model.meshes.size())
    return Error{"a node names mesh " + std::to_string(meshIndex) + ", which does not exist"};
  const tg::Mesh& mesh = model.meshes[meshIndex];
  SharedVertices shared;
  for (size_t p = 0; p < mesh.primitives.size(); ++p) {
    const std::string where =
        "mesh " + std::to_string(meshIndex) + " primitive " + std::to_string(p);
    if (Status st = addPrimitive(model, mesh.primitives[p], world, where, &shared, out); !st.ok())
      return st;
  }
  return {};
}

Expected<glm::dmat4> localMatrix(const tg::Node& node, int index) {
  const std::string name = "node " + std::to_string(index);
  auto finite = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  if (!finite(node.matrix) || !finite(node.translation) || !finite(node.rotation) ||
      !finite(node.scale))
    return Error{name + " has a non-finite transform"};
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) return Error{name + " matrix does not have 16 numbers"};
    return glm::make_mat4(node.matrix.data());  // both column-major
  }
  glm::dmat4 m(1.0);
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) return Error{name + " translation needs 3 numbers"};
    m = glm::translate(m, glm::make_vec3(node.translation.data()));
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) return Error{name + " rotation needs 4 numbers"};
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    m = m * glm::mat4_cast(glm::length(q) > 0.0 ? glm::normalize(q) : glm::dquat(1, 0, 0, 0));
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) return Error{name + " scale needs 3 numbers"};
    m = glm::scale(m, glm::make_vec3(node.scale.data()));
  }
  return m;
}

Status addScene(const tg::Model& model, const tg::Scene& scene, MeshBuilder* out) {
  struct Item {
    int node;
    glm::dmat4 parent;
  };
  std::vector<Item> stack;
  for (auto it = scene.nodes.rbegin(); it != scene.nodes.rend(); ++it)
    stack.push_back({*it, glm::dmat4(1.0)});
  std::vector<char> visited(model.nodes.size(), 0);
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    if (item.node < 0 || static_cast<size_t>(item.node) >= model.nodes.size())
      return Error{"the scene names node " + std::to_string(item.node) + ", which does not exist"};
    // A node reached twice would be a cycle or a node with two parents; glTF allows neither.
    if (visited[item.node]++)
      return Error{"node " + std::to_string(item.node) + " appears twice in the scene hierarchy"};
    const tg::Node& node = model.nodes[item.node];
    Expected<glm::dmat4> local = localMatrix(node, item.node);
    if (!local) return local.error();
    const glm::dmat4 world = item.parent * *local;
    if (node.mesh >= 0)
      if (Status st = addMesh(model, node.mesh, world, out); !st.ok()) return st;
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
      stack.push_back({*it, world});
  }
  return {};
}

// ----------------------------------------------------------------------------- writing

template <class T>
size_t appendBytes(std::vector<unsigned char>* buffer, const std::vector<T>& values) {
  const size_t offset = buffer->size();
  const size_t bytes = values.size() * sizeof(T);
  buffer->resize(offset + bytes);
  if (bytes) std::memcpy(buffer->data() + offset, values.data(), bytes);
  return offset;
}

int addView(tg::Model* model, size_t offset, size_t length, int target) {
  tg::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.target = target;
  model->bufferViews.push_back(view);
  return static_cast<int>(model->bufferViews.size() - 1);
}

int addAccessor(tg::Model* model, int view, int componentType, size_t count, int type) {
  tg::Accessor a;
  a.bufferView = view;
  a.componentType = componentType;
  a.count = count;
  a.type = type;
  model->accessors.push_back(a);
  return static_cast<int>(model->accessors.size() - 1);
}

}  // namespace

Expected<MeshWithParts> readGltf(std::string_view bytes, bool binary,
                                 const std::filesystem::path& resourceDirectory) {
  if (bytes.size() > UINT32_MAX) return Error{"larger than 4 GiB, which glTF does not allow"};
  tg::TinyGLTF loader;
  loader.SetImageLoader(ignoreImage, nullptr);
  FsPolicy policy{!resourceDirectory.empty()};
  loader.SetFsCallbacks(
      tg::FsCallbacks{fileExists, expandNothing, readWholeFile, writeNothing, &policy});
  tg::Model model;
  std::string err, warn;
  const std::string baseDir = resourceDirectory.string();
  bool ok = false;
  try {
    // tinygltf 2.7 throws (std::out_of_range from vector::at) on some malformed files.
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                              reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<unsigned int>(bytes.size()), baseDir)
                : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                             static_cast<unsigned int>(bytes.size()), baseDir);
  } catch (const std::exception& e) {
    return Error{std::string("not valid glTF: tinygltf failed: ") + e.what()};
  }
  if (!ok) {
    std::string why = oneLine(err.empty() ? warn : err);
    return Error{"not valid glTF" + (why.empty() ? std::string() : ": " + why)};
  }

  MeshBuilder builder;
  if (!model.scenes.empty()) {
    const int s =
        model.defaultScene >= 0 && static_cast<size_t>(model.defaultScene) < model.scenes.size()
            ? model.defaultScene
            : 0;
    if (Status st = addScene(model, model.scenes[s], &builder); !st.ok()) return st.error();
  } else {
    for (size_t m = 0; m < model.meshes.size(); ++m)
      if (Status st = addMesh(model, int(m), glm::dmat4(1.0), &builder); !st.ok())
        return st.error();
  }
  TriMesh& mesh = builder.mesh;
  if (mesh.triangles.empty())
    return Error{"contains no faces: no triangle primitive in the scene" +
                 (builder.skippedPrimitives
                      ? " (" + std::to_string(builder.skippedPrimitives) + " point/line primitives)"
                      : std::string())};
  if (std::find(builder.hasNormal.begin(), builder.hasNormal.end(), 0) != builder.hasNormal.end()) {
    const std::vector<glm::vec3> computed = robustVertexNormals(mesh.positions, mesh.triangles);
    for (size_t i = 0; i < mesh.normals.size(); ++i)
      if (!builder.hasNormal[i]) mesh.normals[i] = computed[i];
  }
  if (std::find(builder.hasUv.begin(), builder.hasUv.end(), 1) == builder.hasUv.end())
    mesh.uvs.clear();
  return MeshWithParts{std::move(builder.mesh), std::move(builder.parts)};
}

namespace {

double srgbToLinear(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

int addMaterial(tg::Model* model, const MeshMaterial& m) {
  tg::Material out;
  out.name = m.name;
  out.pbrMetallicRoughness.baseColorFactor = {
      srgbToLinear(m.baseColor.r), srgbToLinear(m.baseColor.g), srgbToLinear(m.baseColor.b), 1.0};
  out.pbrMetallicRoughness.roughnessFactor = m.roughness;
  out.pbrMetallicRoughness.metallicFactor = m.metallic;
  // The face is an open shell: its inside shows past its border and through the mouth.
  out.doubleSided = true;
  model->materials.push_back(out);
  return int(model->materials.size() - 1);
}

int addIndexAccessor(tg::Model* model, int view, size_t firstTriangle, size_t triangles) {
  tg::Accessor a;
  a.bufferView = view;
  a.byteOffset = firstTriangle * 12;
  a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  a.count = triangles * 3;
  a.type = TINYGLTF_TYPE_SCALAR;
  model->accessors.push_back(a);
  return int(model->accessors.size() - 1);
}

}  // namespace

void addPartPrimitives(tg::Model* model, const tg::Primitive& shared, int indexView,
                       size_t triangles, const std::vector<MeshPart>& parts, tg::Mesh* mesh) {
  if (parts.empty()) {
    tg::Primitive p = shared;
    p.indices = addIndexAccessor(model, indexView, 0, triangles);
    mesh->primitives.push_back(std::move(p));
    return;
  }
  size_t first = 0;
  for (const MeshPart& part : parts) {
    if (part.triangleCount == 0) continue;  // glTF has no empty accessors
    tg::Primitive p = shared;
    p.indices = addIndexAccessor(model, indexView, first, part.triangleCount);
    p.material = addMaterial(model, part.material);
    mesh->primitives.push_back(std::move(p));
    first += part.triangleCount;
  }
}

Expected<std::string> writeGltf(const TriMesh& mesh, bool binary, const std::string& name,
                                const std::vector<MeshPart>& parts) {
  const size_t nv = mesh.positions.size();
  std::vector<glm::vec3> metres(nv);
  for (size_t i = 0; i < nv; ++i) metres[i] = mesh.positions[i] / float(kMillimetresPerMetre);
  const Aabb box = boundingBox(metres);

  tg::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Mimic";
  model.buffers.emplace_back();
  std::vector<unsigned char>& data = model.buffers[0].data;

  tg::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  const size_t posOffset = appendBytes(&data, metres);
  prim.attributes["POSITION"] =
      addAccessor(&model, addView(&model, posOffset, nv * 12, TINYGLTF_TARGET_ARRAY_BUFFER),
                  TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC3);
  model.accessors.back().minValues = {box.min.x, box.min.y, box.min.z};
  model.accessors.back().maxValues = {box.max.x, box.max.y, box.max.z};
  const size_t nrmOffset = appendBytes(&data, mesh.normals);
  prim.attributes["NORMAL"] =
      addAccessor(&model, addView(&model, nrmOffset, nv * 12, TINYGLTF_TARGET_ARRAY_BUFFER),
                  TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC3);
  if (!mesh.uvs.empty()) {
    const size_t uvOffset = appendBytes(&data, mesh.uvs);
    prim.attributes["TEXCOORD_0"] =
        addAccessor(&model, addView(&model, uvOffset, nv * 8, TINYGLTF_TARGET_ARRAY_BUFFER),
                    TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC2);
  }
  const size_t idxOffset = appendBytes(&data, mesh.triangles);
  const int indexView =
      addView(&model, idxOffset, mesh.triangles.size() * 12, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);

  tg::Mesh m;
  m.name = name;
  addPartPrimitives(&model, prim, indexView, mesh.triangles.size(), parts, &m);
  model.meshes.push_back(m);
  tg::Node node;
  node.name = name;
  node.mesh = 0;
  model.nodes.push_back(node);
  tg::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  tg::TinyGLTF writer;
  std::ostringstream out;
  try {
    if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/!binary, binary) || !out)
      return Error{"tinygltf could not encode the mesh"};
  } catch (const std::exception& e) {
    return Error{std::string("tinygltf could not encode the mesh: ") + e.what()};
  }
  return out.str();
}

}  // namespace mimic::detail
