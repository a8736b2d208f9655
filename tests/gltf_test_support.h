#pragma once
// Shared by the glTF animation tests: Khronos' validator (tools/gltf-validator, installed by
// tools/install-deps.sh) and an accessor decoder written from the glTF 2.0 specification, so
// the tests read Mimic's files without Mimic's own code.
#include <sys/wait.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <glm/vec3.hpp>

namespace mimic::gltf_test {

struct ValidatorRun {
  int status = -1;  // the script's exit status: 0 no errors, 1 errors, 2 could not run
  std::string output;
};

// Fails the calling test (ADD_FAILURE) when node or the validator package is missing.
inline ValidatorRun runValidator(const std::filesystem::path& file) {
  const std::filesystem::path toolDir =
      std::filesystem::path(MIMIC_SOURCE_DIR) / "tools" / "gltf-validator";
  ValidatorRun r;
  if (std::system("command -v node > /dev/null 2>&1") != 0) {
    ADD_FAILURE() << "node is not installed: run tools/install-deps.sh";
    return r;
  }
  if (!std::filesystem::exists(toolDir / "node_modules" / "gltf-validator")) {
    ADD_FAILURE() << "the gltf-validator npm package is missing: run tools/install-deps.sh";
    return r;
  }
  const std::string cmd =
      "node '" + (toolDir / "validate.js").string() + "' '" + file.string() + "' 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) {
    ADD_FAILURE() << "popen failed";
    return r;
  }
  char buf[512];
  while (size_t n = std::fread(buf, 1, sizeof buf, pipe)) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline bool loadModel(const std::filesystem::path& file, tinygltf::Model* model, std::string* err) {
  tinygltf::TinyGLTF loader;
  std::string warn;
  const bool binary = file.extension() == ".glb";
  return binary ? loader.LoadBinaryFromFile(model, err, &warn, file.string())
                : loader.LoadASCIIFromFile(model, err, &warn, file.string());
}

// Bytes of a bufferView from `offset`, checked against the view and the buffer.
inline const unsigned char* viewBytes(const tinygltf::Model& m, int view, size_t offset,
                                      size_t length) {
  if (view < 0 || size_t(view) >= m.bufferViews.size()) return nullptr;
  const tinygltf::BufferView& v = m.bufferViews[size_t(view)];
  const std::vector<unsigned char>& b = m.buffers.at(size_t(v.buffer)).data;
  if (offset + length > v.byteLength || v.byteOffset + v.byteLength > b.size()) return nullptr;
  return b.data() + v.byteOffset + offset;
}

// A FLOAT accessor of `components` per element, dense or sparse (over zeros or over its
// bufferView), as the specification defines it. Empty on any inconsistency.
inline std::vector<float> decodeFloats(const tinygltf::Model& m, int index, int components) {
  const tinygltf::Accessor& a = m.accessors.at(size_t(index));
  if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ||
      tinygltf::GetNumComponentsInType(uint32_t(a.type)) != components)
    return {};
  std::vector<float> out(a.count * size_t(components), 0.0f);
  const size_t elem = sizeof(float) * size_t(components);
  if (a.bufferView >= 0) {
    const size_t stride = m.bufferViews[size_t(a.bufferView)].byteStride
                              ? m.bufferViews[size_t(a.bufferView)].byteStride
                              : elem;
    for (size_t i = 0; i < a.count; ++i) {
      const unsigned char* p = viewBytes(m, a.bufferView, a.byteOffset + i * stride, elem);
      if (!p) return {};
      std::memcpy(&out[i * size_t(components)], p, elem);
    }
  }
  if (a.sparse.isSparse) {
    const size_t count = size_t(a.sparse.count);
    const int ct = a.sparse.indices.componentType;
    const size_t isz = ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT  ? 2
                       : ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT  ? 4
                       : ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ? 1
                                                                     : 0;
    if (isz == 0) return {};
    const unsigned char* ip =
        viewBytes(m, a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), count * isz);
    const unsigned char* vp =
        viewBytes(m, a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), count * elem);
    if (!ip || !vp) return {};
    for (size_t s = 0; s < count; ++s) {
      uint32_t i = 0;
      if (isz == 1) i = ip[s];
      if (isz == 2) {
        uint16_t v;
        std::memcpy(&v, ip + 2 * s, 2);
        i = v;
      }
      if (isz == 4) std::memcpy(&i, ip + 4 * s, 4);
      if (i >= a.count) return {};
      std::memcpy(&out[size_t(i) * size_t(components)], vp + s * elem, elem);
    }
  }
  return out;
}

inline std::vector<glm::vec3> decodeVec3(const tinygltf::Model& m, int index) {
  const std::vector<float> f = decodeFloats(m, index, 3);
  std::vector<glm::vec3> v(f.size() / 3);
  for (size_t i = 0; i < v.size(); ++i) v[i] = {f[3 * i], f[3 * i + 1], f[3 * i + 2]};
  return v;
}

// The model's single primitive's attribute `name` of morph target `t` (-1: the base).
inline int attributeAccessor(const tinygltf::Model& m, int t, const std::string& name) {
  const tinygltf::Primitive& p = m.meshes.at(0).primitives.at(0);
  const std::map<std::string, int>& attrs = t < 0 ? p.attributes : p.targets.at(size_t(t));
  auto it = attrs.find(name);
  return it == attrs.end() ? -1 : it->second;
}

// Positions in millimetres of target `t` applied fully to the base (float sums, as a
// renderer computes them, then scaled).
inline std::vector<glm::vec3> framePositionsMm(const tinygltf::Model& m, int t) {
  std::vector<glm::vec3> base = decodeVec3(m, attributeAccessor(m, -1, "POSITION"));
  const std::vector<glm::vec3> d = decodeVec3(m, attributeAccessor(m, t, "POSITION"));
  if (d.size() != base.size()) return {};
  for (size_t i = 0; i < base.size(); ++i) base[i] = (base[i] + d[i]) * 1000.0f;
  return base;
}

inline std::vector<glm::vec3> frameNormals(const tinygltf::Model& m, int t) {
  std::vector<glm::vec3> base = decodeVec3(m, attributeAccessor(m, -1, "NORMAL"));
  const std::vector<glm::vec3> d = decodeVec3(m, attributeAccessor(m, t, "NORMAL"));
  if (d.size() != base.size()) return {};
  for (size_t i = 0; i < base.size(); ++i) base[i] += d[i];
  return base;
}

// A primitive's triangles (TRIANGLES mode, unsigned byte/short/int indices), read from the
// bytes as the specification lays them out. Empty on any inconsistency.
inline std::vector<std::array<uint32_t, 3>> decodeTriangles(const tinygltf::Model& m,
                                                            const tinygltf::Primitive& p) {
  if (p.indices < 0 || (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES)) return {};
  const tinygltf::Accessor& a = m.accessors.at(size_t(p.indices));
  const size_t size = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT     ? 4
                      : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                      : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE  ? 1
                                                                                  : 0;
  if (size == 0 || a.count % 3 != 0 || a.type != TINYGLTF_TYPE_SCALAR) return {};
  const unsigned char* bytes = viewBytes(m, a.bufferView, a.byteOffset, a.count * size);
  if (!bytes) return {};
  std::vector<std::array<uint32_t, 3>> out(a.count / 3);
  for (size_t i = 0; i < a.count; ++i) {
    uint32_t v = 0;
    std::memcpy(&v, bytes + i * size, size);  // little-endian, as glTF is
    out[i / 3][i % 3] = v;
  }
  return out;
}

}  // namespace mimic::gltf_test
