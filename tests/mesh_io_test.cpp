// Mesh IO: round trips through every format, hand-written files of each kind, every error
// path (each error names the file and the problem), robustness against cut and corrupted
// bytes, and Khronos' validator on the glTF Mimic writes.

#include "mimic/io/mesh_io.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "gltf_test_support.h"
#include "mimic/util/atomic_file.h"
// Internal reader stages, to prove the cross-check against OpenMesh is live.
#include "../src/io/mesh_io_detail.h"

namespace mimic {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// ------------------------------------------------------------------------------ helpers

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("mimic_mesh_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path file(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

std::string slurp(const fs::path& path) {
  Expected<std::string> bytes = readFile(path);
  return bytes ? *bytes : std::string();
}

double signedVolume(const TriMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles)
    v += glm::dot(glm::dvec3(m.positions[t[0]]),
                  glm::cross(glm::dvec3(m.positions[t[1]]), glm::dvec3(m.positions[t[2]])));
  return v / 6.0;
}

// A closed, consistently oriented ellipsoid in millimetres (a head-sized blob), optionally
// with texture coordinates.
TriMesh makeEllipsoid(int rings, int segments, bool withUvs) {
  TriMesh m;
  const glm::vec3 radii(71.5f, 103.25f, 88.125f);
  const float pi = 3.14159265358979f;
  m.positions.push_back({0.0f, radii.y, 0.0f});
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const float theta = pi * float(r) / float(rings),
                  phi = 2.0f * pi * float(s) / float(segments);
      m.positions.push_back({radii.x * std::sin(theta) * std::cos(phi), radii.y * std::cos(theta),
                             radii.z * std::sin(theta) * std::sin(phi)});
    }
  m.positions.push_back({0.0f, -radii.y, 0.0f});
  const uint32_t south = uint32_t(m.positions.size() - 1);
  auto ring = [&](int r, int s) { return uint32_t(1 + (r - 1) * segments + (s % segments)); };
  for (int s = 0; s < segments; ++s) {
    m.triangles.push_back({0, ring(1, s + 1), ring(1, s)});
    m.triangles.push_back({south, ring(rings - 1, s), ring(rings - 1, s + 1)});
    for (int r = 1; r + 1 < rings; ++r) {
      m.triangles.push_back({ring(r, s), ring(r, s + 1), ring(r + 1, s)});
      m.triangles.push_back({ring(r + 1, s), ring(r, s + 1), ring(r + 1, s + 1)});
    }
  }
  if (signedVolume(m) < 0)
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  if (withUvs)
    for (size_t i = 0; i < m.positions.size(); ++i)
      m.uvs.push_back({float(i % 17) / 16.0f, float(i % 5) * 0.125f});
  return m;
}

// Little-endian / big-endian binary builders.
template <class T>
void put(std::string* s, T value, bool bigEndian = false) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (bigEndian) std::reverse(bytes, bytes + sizeof(T));
  s->append(bytes, sizeof(T));
}

std::string binaryStl(const std::vector<std::array<glm::vec3, 3>>& facets, uint32_t declared) {
  std::string s(80, ' ');
  s.replace(0, 11, "mimic test ");
  put<uint32_t>(&s, declared);
  for (const auto& f : facets) {
    for (int k = 0; k < 3; ++k) put<float>(&s, 0.0f);
    for (const glm::vec3& p : f)
      for (int k = 0; k < 3; ++k) put<float>(&s, p[k]);
    put<uint16_t>(&s, 0);
  }
  return s;
}

const std::vector<glm::vec3> kTetra = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
// Outward (counter-clockwise seen from outside) faces of kTetra.
const std::vector<std::array<uint32_t, 3>> kTetraFaces = {
    {0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

std::vector<std::array<glm::vec3, 3>> tetraFacets() {
  std::vector<std::array<glm::vec3, 3>> f;
  for (const auto& t : kTetraFaces) f.push_back({kTetra[t[0]], kTetra[t[1]], kTetra[t[2]]});
  return f;
}

std::string base64(const std::string& in) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < in.size() ? abc[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? abc[v & 63] : '=';
  }
  return out;
}

std::string glb(std::string json, std::string bin) {
  while (json.size() % 4) json += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string s = "glTF";
  put<uint32_t>(&s, 2);
  put<uint32_t>(&s, uint32_t(12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size())));
  put<uint32_t>(&s, uint32_t(json.size()));
  put<uint32_t>(&s, 0x4E4F534A);
  s += json;
  if (!bin.empty()) {
    put<uint32_t>(&s, uint32_t(bin.size()));
    put<uint32_t>(&s, 0x004E4942);
    s += bin;
  }
  return s;
}

// Tetrahedron in metres (float32 positions) followed by `indexBytes` of indices.
std::string tetraBufferMetres() {
  std::string b;
  for (const glm::vec3& p : kTetra)
    for (int k = 0; k < 3; ++k) put<float>(&b, p[k] / 1000.0f);
  return b;
}

nlohmann::json tetraGltfJson(int indexComponentType, size_t indexOffset, size_t indexBytes,
                             size_t bufferBytes) {
  return {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bufferBytes}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", indexOffset}, {"byteLength", indexBytes}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
        {{"bufferView", 1},
         {"componentType", indexComponentType},
         {"count", 12},
         {"type", "SCALAR"}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
  };
}

// Triangles as sets of corner positions, each rotated to start at its smallest corner, so that
// meshes with different vertex numbering (STL) compare equal.
using PosTriangle = std::array<std::array<float, 3>, 3>;
std::multiset<PosTriangle> positionTriangles(const TriMesh& m) {
  std::multiset<PosTriangle> out;
  for (const auto& t : m.triangles) {
    PosTriangle pt;
    for (int k = 0; k < 3; ++k)
      pt[k] = {m.positions[t[k]].x, m.positions[t[k]].y, m.positions[t[k]].z};
    const auto first = std::min_element(pt.begin(), pt.end()) - pt.begin();
    std::rotate(pt.begin(), pt.begin() + first, pt.end());
    out.insert(pt);
  }
  return out;
}

void expectError(const Expected<TriMesh>& r, const fs::path& path, const std::string& problem) {
  ASSERT_FALSE(r.ok()) << "expected an error about '" << problem << "' for " << path;
  EXPECT_THAT(r.error().message, StartsWith(path.string()));
  EXPECT_THAT(r.error().message, HasSubstr(problem));
}

Expected<TriMesh> readText(const TempDir& dir, const std::string& name, const std::string& text,
                           const MeshReadOptions& options = {}) {
  writeBytes(dir.file(name), text);
  return readMesh(dir.file(name), options);
}

// ------------------------------------------------------------------------------ formats

TEST(MeshFormat, ExtensionsAreCaseInsensitiveAndUnknownOnesAreErrors) {
  EXPECT_EQ(*meshFormatFromPath("a/face.OBJ"), MeshFormat::Obj);
  EXPECT_EQ(*meshFormatFromPath("face.Ply"), MeshFormat::Ply);
  EXPECT_EQ(*meshFormatFromPath("face.off"), MeshFormat::Off);
  EXPECT_EQ(*meshFormatFromPath("face.STL"), MeshFormat::Stl);
  EXPECT_EQ(*meshFormatFromPath("face.gltf"), MeshFormat::Gltf);
  EXPECT_EQ(*meshFormatFromPath("face.GlB"), MeshFormat::Glb);
  for (const char* bad : {"face.fbx", "face", "face.obj.bak"}) {
    Expected<MeshFormat> f = meshFormatFromPath(bad);
    ASSERT_FALSE(f.ok()) << bad;
    EXPECT_THAT(f.error().message, StartsWith(bad));
    EXPECT_THAT(f.error().message, HasSubstr("unknown mesh format"));
  }
}

// ------------------------------------------------------------------------------ round trips

struct RoundTripCase {
  std::string file;
  bool binary;
  bool keepsIndexing;  // STL re-derives vertices from positions
  bool keepsUvs;
  bool metres;  // glTF: positions pass through metres
};

class MeshRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(MeshRoundTrip, PreservesGeometryNormalsAndTextureCoordinates) {
  const RoundTripCase& c = GetParam();
  TempDir dir;
  const TriMesh original = makeEllipsoid(9, 14, c.keepsUvs);
  ASSERT_TRUE(checkMesh(original).ok());
  const std::vector<glm::vec3> normals =
      computeVertexNormals(original.positions, original.triangles);
  MeshWriteOptions wo;
  wo.binary = c.binary;
  const fs::path path = dir.file(c.file);
  Status st = writeMesh(path, original, wo);
  ASSERT_TRUE(st.ok()) << st.error().message;
  Expected<TriMesh> back = readMesh(path);
  ASSERT_TRUE(back.ok()) << back.error().message;

  ASSERT_EQ(back->triangleCount(), original.triangleCount());
  ASSERT_EQ(back->vertexCount(), original.vertexCount());
  EXPECT_GT(signedVolume(*back), 0.0) << "orientation flipped";
  if (c.keepsIndexing) {
    EXPECT_EQ(back->triangles, original.triangles);
    for (size_t i = 0; i < original.vertexCount(); ++i) {
      if (c.metres) {
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(back->positions[i][k], original.positions[i][k],
                      1e-6 * std::abs(original.positions[i][k]) + 1e-9);
      } else {
        EXPECT_EQ(back->positions[i], original.positions[i]) << "vertex " << i;
      }
      ASSERT_EQ(back->normals.size(), original.vertexCount());
      EXPECT_NEAR(glm::length(back->normals[i] - normals[i]), 0.0f, 1e-6f) << "normal " << i;
    }
    if (c.keepsUvs) {
      EXPECT_EQ(back->uvs, original.uvs);
    }
  } else {
    EXPECT_EQ(positionTriangles(*back), positionTriangles(original));
    EXPECT_TRUE(back->normals.empty());  // STL has facet normals only
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, MeshRoundTrip,
    ::testing::Values(RoundTripCase{"face.obj", false, true, true, false},
                      RoundTripCase{"face_bin.ply", true, true, true, false},
                      RoundTripCase{"face_ascii.ply", false, true, true, false},
                      RoundTripCase{"face.off", false, true, true, false},
                      RoundTripCase{"face_bin.stl", true, false, false, false},
                      RoundTripCase{"face_ascii.stl", false, false, false, false},
                      RoundTripCase{"face.gltf", false, true, true, true},
                      RoundTripCase{"face.glb", true, true, true, true}),
    [](const auto& info) {
      std::string n = info.param.file;
      std::replace(n.begin(), n.end(), '.', '_');
      return n;
    });

TEST(MeshWrite, BinaryOptionSelectsTheEncoding) {
  TempDir dir;
  const TriMesh m = makeEllipsoid(5, 6, false);
  MeshWriteOptions ascii;
  ascii.binary = false;
  ASSERT_TRUE(writeMesh(dir.file("b.ply"), m).ok());
  ASSERT_TRUE(writeMesh(dir.file("a.ply"), m, ascii).ok());
  ASSERT_TRUE(writeMesh(dir.file("b.stl"), m).ok());
  ASSERT_TRUE(writeMesh(dir.file("a.stl"), m, ascii).ok());
  EXPECT_THAT(slurp(dir.file("b.ply")), HasSubstr("format binary_little_endian 1.0"));
  EXPECT_THAT(slurp(dir.file("a.ply")), HasSubstr("format ascii 1.0"));
  EXPECT_THAT(slurp(dir.file("a.ply")), HasSubstr("property float nx"));
  EXPECT_EQ(slurp(dir.file("b.stl")).size(), 84 + 50 * m.triangleCount());
  EXPECT_THAT(slurp(dir.file("a.stl")), StartsWith("solid"));
}

TEST(MeshWrite, AlwaysWritesNormalsAndNormalisesGivenOnes) {
  TempDir dir;
  TriMesh m = makeEllipsoid(6, 8, false);
  const std::vector<glm::vec3> unit = computeVertexNormals(m.positions, m.triangles);
  m.normals = unit;
  for (glm::vec3& n : m.normals) n *= 3.5f;  // not unit length
  ASSERT_TRUE(writeMesh(dir.file("n.obj"), m).ok());
  Expected<TriMesh> back = readMesh(dir.file("n.obj"));
  ASSERT_TRUE(back.ok()) << back.error().message;
  for (size_t i = 0; i < unit.size(); ++i)
    EXPECT_NEAR(glm::length(back->normals[i] - unit[i]), 0.0f, 1e-6f);
  EXPECT_THAT(slurp(dir.file("n.obj")), HasSubstr("vn "));
}

TEST(MeshWrite, GltfHasTheStructureTheSpecificationRequires) {
  TempDir dir;
  const TriMesh m = makeEllipsoid(5, 7, true);
  MeshWriteOptions wo;
  wo.name = "subject_42";
  ASSERT_TRUE(writeMesh(dir.file("f.gltf"), m, wo).ok());
  const nlohmann::json j = nlohmann::json::parse(slurp(dir.file("f.gltf")));
  EXPECT_EQ(j["asset"]["version"], "2.0");
  EXPECT_EQ(j["asset"]["generator"], "Mimic");
  EXPECT_EQ(j["meshes"][0]["name"], "subject_42");
  const auto& prim = j["meshes"][0]["primitives"][0];
  const auto& pos = j["accessors"][prim["attributes"]["POSITION"].get<int>()];
  const Aabb box = boundingBox(m.positions);
  for (int k = 0; k < 3; ++k) {
    EXPECT_FLOAT_EQ(pos["min"][k].get<float>(), box.min[k] / 1000.0f);
    EXPECT_FLOAT_EQ(pos["max"][k].get<float>(), box.max[k] / 1000.0f);
  }
  EXPECT_TRUE(prim["attributes"].contains("NORMAL"));
  EXPECT_TRUE(prim["attributes"].contains("TEXCOORD_0"));
  const auto& idx = j["accessors"][prim["indices"].get<int>()];
  EXPECT_EQ(idx["componentType"], 5125);
  EXPECT_EQ(idx["count"], 3 * m.triangleCount());
  EXPECT_EQ(j["bufferViews"][idx["bufferView"].get<int>()]["target"], 34963);
  EXPECT_EQ(j["bufferViews"][pos["bufferView"].get<int>()]["target"], 34962);
  EXPECT_THAT(j["buffers"][0]["uri"].get<std::string>(),
              StartsWith("data:application/octet-stream;base64,"));
}

// The sRGB transfer function (IEC 61966-2-1), for the materials' linear colours.
double linearFromSrgb(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

std::vector<MeshPart> twoParts(size_t triangles, size_t second) {
  return {{triangles - second, {"skin", {0.80f, 0.62f, 0.54f}, 0.5f, 0.0f}},
          {second, {"mouth_interior", {0.20f, 0.06f, 0.06f}, 0.9f, 0.0f}}};
}

TEST(MeshWrite, PartsAreGltfPrimitivesWithTheirMaterialsOnTheSameVertices) {
  TempDir dir;
  const TriMesh m = makeEllipsoid(5, 7, true);
  MeshWriteOptions wo;
  wo.parts = twoParts(m.triangleCount(), 9);
  for (const char* name : {"f.gltf", "f.glb"}) {
    ASSERT_TRUE(writeMesh(dir.file(name), m, wo).ok()) << name;
    tinygltf::Model model;
    std::string err;
    ASSERT_TRUE(gltf_test::loadModel(dir.file(name), &model, &err)) << err;
    ASSERT_EQ(model.meshes.size(), 1u);
    const auto& prims = model.meshes[0].primitives;
    ASSERT_EQ(prims.size(), 2u) << name;
    // One set of vertices: both primitives name the same accessors.
    EXPECT_EQ(prims[0].attributes, prims[1].attributes);
    // Each primitive holds its run of the triangles, in order.
    const auto skin = gltf_test::decodeTriangles(model, prims[0]);
    const auto mouth = gltf_test::decodeTriangles(model, prims[1]);
    const std::vector<std::array<uint32_t, 3>> first(m.triangles.begin(), m.triangles.end() - 9);
    const std::vector<std::array<uint32_t, 3>> last(m.triangles.end() - 9, m.triangles.end());
    EXPECT_EQ(skin, first);
    EXPECT_EQ(mouth, last);
    for (size_t p = 0; p < 2; ++p) {
      ASSERT_GE(prims[p].material, 0);
      const tinygltf::Material& mat = model.materials.at(size_t(prims[p].material));
      const MeshMaterial& want = wo.parts[p].material;
      EXPECT_EQ(mat.name, want.name);
      EXPECT_TRUE(mat.doubleSided);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(mat.pbrMetallicRoughness.baseColorFactor[size_t(c)],
                    linearFromSrgb(want.baseColor[c]), 1e-6);
      EXPECT_NEAR(mat.pbrMetallicRoughness.roughnessFactor, want.roughness, 1e-6);
      EXPECT_EQ(mat.pbrMetallicRoughness.metallicFactor, 0.0);
    }
    // Mimic's reader joins the shared vertices: the mesh that was written.
    Expected<TriMesh> back = readMesh(dir.file(name));
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->vertexCount(), m.vertexCount());
    EXPECT_EQ(back->triangles, m.triangles);
    for (size_t i = 0; i < m.positions.size(); ++i)
      EXPECT_NEAR(glm::length(back->positions[i] - m.positions[i]), 0.0f, 1e-4f);
    // ... and its parts, the materials back in sRGB.
    Expected<MeshWithParts> parted = readMeshWithParts(dir.file(name));
    ASSERT_TRUE(parted.ok()) << parted.error().message;
    EXPECT_EQ(parted->mesh.triangles, m.triangles);
    ASSERT_EQ(parted->parts.size(), 2u);
    for (size_t p = 0; p < 2; ++p) {
      const MeshMaterial& got = parted->parts[p].material;
      const MeshMaterial& want = wo.parts[p].material;
      EXPECT_EQ(parted->parts[p].triangleCount, wo.parts[p].triangleCount);
      EXPECT_EQ(got.name, want.name);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got.baseColor[c], want.baseColor[c], 1e-6f);
      EXPECT_FLOAT_EQ(got.roughness, want.roughness);
      EXPECT_EQ(got.metallic, 0.0f);
    }
    const gltf_test::ValidatorRun r = gltf_test::runValidator(dir.file(name));
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("\"numErrors\":0")) << r.output;
    EXPECT_THAT(r.output, HasSubstr("\"numWarnings\":0")) << r.output;
  }
  // An empty part has no primitive (glTF has no empty accessors).
  wo.parts = twoParts(m.triangleCount(), 0);
  ASSERT_TRUE(writeMesh(dir.file("one.gltf"), m, wo).ok());
  const nlohmann::json j = nlohmann::json::parse(slurp(dir.file("one.gltf")));
  EXPECT_EQ(j["meshes"][0]["primitives"].size(), 1u);
  EXPECT_EQ(j["materials"].size(), 1u);
  EXPECT_EQ(j["materials"][0]["name"], "skin");
}

TEST(MeshReadKnown, GltfPrimitivesJoinOnlyWhenTheyShareEveryAttribute) {
  // Two primitives over the same POSITION accessor but only one with NORMAL are two vertex
  // sets; the same mesh under two nodes is two instances.
  TempDir dir;
  const TriMesh m = makeEllipsoid(4, 5, false);
  MeshWriteOptions wo;
  wo.parts = twoParts(m.triangleCount(), 4);
  ASSERT_TRUE(writeMesh(dir.file("f.gltf"), m, wo).ok());
  nlohmann::json j = nlohmann::json::parse(slurp(dir.file("f.gltf")));
  j["meshes"][0]["primitives"][1]["attributes"].erase("NORMAL");
  writeBytes(dir.file("split.gltf"), j.dump());
  Expected<TriMesh> split = readMesh(dir.file("split.gltf"));
  ASSERT_TRUE(split.ok()) << split.error().message;
  EXPECT_EQ(split->vertexCount(), 2 * m.vertexCount());
  EXPECT_EQ(split->triangleCount(), m.triangleCount());
  j = nlohmann::json::parse(slurp(dir.file("f.gltf")));
  j["nodes"].push_back({{"mesh", 0}, {"translation", {0.5, 0.0, 0.0}}});
  j["scenes"][0]["nodes"].push_back(1);
  writeBytes(dir.file("two.gltf"), j.dump());
  Expected<TriMesh> two = readMesh(dir.file("two.gltf"));
  ASSERT_TRUE(two.ok()) << two.error().message;
  EXPECT_EQ(two->vertexCount(), 2 * m.vertexCount());
  EXPECT_EQ(two->triangleCount(), 2 * m.triangleCount());
}

TEST(MeshWrite, PartsAreObjGroupsWithMaterialNames) {
  TempDir dir;
  const TriMesh m = makeEllipsoid(5, 7, true);
  MeshWriteOptions wo;
  wo.parts = twoParts(m.triangleCount(), 9);
  ASSERT_TRUE(writeMesh(dir.file("f.obj"), m, wo).ok());
  // Each group line pair comes right before its part's first face.
  const std::string text = slurp(dir.file("f.obj"));
  std::vector<std::string> lines;
  for (size_t pos = 0; pos < text.size();) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    lines.push_back(text.substr(pos, end - pos));
    pos = end + 1;
  }
  size_t faces = 0;
  std::vector<std::pair<size_t, std::string>> groups;  // (faces before it, name)
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("f ", 0) == 0) ++faces;
    if (lines[i].rfind("g ", 0) == 0) {
      groups.push_back({faces, lines[i].substr(2)});
      ASSERT_LT(i + 1, lines.size());
      EXPECT_EQ(lines[i + 1], "usemtl " + lines[i].substr(2));
    }
  }
  EXPECT_EQ(faces, m.triangleCount());
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0], std::make_pair(size_t(0), std::string("skin")));
  EXPECT_EQ(groups[1], std::make_pair(m.triangleCount() - 9, std::string("mouth_interior")));
  Expected<TriMesh> back = readMesh(dir.file("f.obj"));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->triangles, m.triangles);
  // The groups read back as the parts (names only: no .mtl is written or read).
  Expected<MeshWithParts> parted = readMeshWithParts(dir.file("f.obj"));
  ASSERT_TRUE(parted.ok()) << parted.error().message;
  ASSERT_EQ(parted->parts.size(), 2u);
  EXPECT_EQ(parted->parts[0].material.name, "skin");
  EXPECT_EQ(parted->parts[1].material.name, "mouth_interior");
  EXPECT_EQ(parted->parts[0].triangleCount, m.triangleCount() - 9);
  EXPECT_EQ(parted->parts[1].triangleCount, 9u);
  EXPECT_EQ(parted->parts[1].material.baseColor, MeshMaterial{}.baseColor);
  // Formats without materials write the same triangles, parts or not.
  for (const char* ext : {"x.ply", "x.off", "x.stl"}) {
    MeshWriteOptions plain;
    Expected<std::string> a = writeMeshToBytes(m, *meshFormatFromPath(ext), "x", wo);
    Expected<std::string> b = writeMeshToBytes(m, *meshFormatFromPath(ext), "x", plain);
    ASSERT_TRUE(a.ok() && b.ok()) << ext;
    EXPECT_EQ(*a, *b) << ext;
  }
}

TEST(MeshWrite, BadPartsAreRefusedNamingThePart) {
  TempDir dir;
  const TriMesh m = makeEllipsoid(4, 5, false);
  auto refused = [&](std::vector<MeshPart> parts, const std::string& problem) {
    MeshWriteOptions wo;
    wo.parts = std::move(parts);
    for (const char* name : {"p.glb", "p.obj", "p.ply"}) {
      const Status st = writeMesh(dir.file(name), m, wo);
      ASSERT_FALSE(st.ok()) << problem;
      EXPECT_THAT(st.error().message, HasSubstr(dir.file(name).string()));
      EXPECT_THAT(st.error().message, HasSubstr(problem));
      EXPECT_FALSE(fs::exists(dir.file(name)));
    }
  };
  const size_t n = m.triangleCount();
  refused(twoParts(n + 1, 3), "the parts hold " + std::to_string(n + 1) + " triangles");
  std::vector<MeshPart> p = twoParts(n, 3);
  p[1].material.name = "mouth interior";
  refused(p, "part 1 ('mouth interior'): the material name");
  p = twoParts(n, 3);
  p[1].material.name = "skin";
  refused(p, "used twice");
  p = twoParts(n, 3);
  p[0].material.baseColor.g = 1.5f;
  refused(p, "part 0 ('skin'): baseColor");
  p = twoParts(n, 3);
  p[1].material.roughness = std::nanf("");
  refused(p, "roughness");
}

// ------------------------------------------------------------------------------ known files

// The (name, triangle count) of each part readMeshWithParts finds in `text`.
std::vector<std::pair<std::string, size_t>> partsOf(const std::string& text, const char* ext) {
  Expected<MeshWithParts> m =
      readMeshWithPartsFromBytes(text, *meshFormatFromPath(ext), ext, MeshReadOptions{false, {}});
  EXPECT_TRUE(m.ok()) << m.error().message;
  std::vector<std::pair<std::string, size_t>> out;
  if (!m) return out;
  EXPECT_TRUE(validateMeshParts(m->parts, m->mesh.triangleCount()).ok());
  for (const MeshPart& p : m->parts) out.push_back({p.material.name, p.triangleCount});
  return out;
}

TEST(MeshReadKnown, ObjWithCommentsGroupsMaterialsQuadsAndNegativeIndices) {
  TempDir dir;
  const std::string obj =
      "# a unit cube's top and a tetra-ish fan\r\n"
      "mtllib missing_on_purpose.mtl\n"
      "o thing\ng top\nusemtl skin\ns 1\n"
      "v 0 0 0\nv 1 0 0\nv 1 0 -1\nv 0 0 -1\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5\n"
      "vn 0 1 0\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
      "v 0.5 1 -0.5   \n"
      "f -5//1 -1//1 -4//1\n"
      "l 1 2\n";
  Expected<TriMesh> m = readText(dir, "known.obj", obj, MeshReadOptions{false, {}});
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_EQ(m->vertexCount(), 5u);
  const std::vector<std::array<uint32_t, 3>> tris = {{0, 1, 2}, {0, 2, 3}, {0, 4, 1}};
  EXPECT_EQ(m->triangles, tris);
  EXPECT_EQ(m->positions[4], glm::vec3(0.5f, 1.0f, -0.5f));
  EXPECT_EQ(m->normals[0], glm::vec3(0, 1, 0));
  EXPECT_EQ(m->uvs[2], glm::vec2(1, 1));
  EXPECT_EQ(m->uvs[3], glm::vec2(0.5f, 0.0f));  // "vt 0.5": v defaults to 0
  // Vertex 4 has no normal in the file: it gets the computed one.
  EXPECT_NEAR(glm::length(m->normals[4]), 1.0f, 1e-6f);
  EXPECT_EQ(partsOf(obj, "known.obj"), (std::vector<std::pair<std::string, size_t>>{{"skin", 3}}));
}

TEST(MeshReadKnown, ObjUsemtlRunsBecomePartsCountedInTriangles) {
  using Parts = std::vector<std::pair<std::string, size_t>>;
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\n";
  // A quad fans into two triangles; faces before the first usemtl are `default`; a name met
  // again later is made distinct; spaces and other characters become '_'; repeating the
  // current material changes nothing.
  EXPECT_EQ(partsOf(verts + "f 1 2 5\nusemtl a\nf 1 2 3 4\nusemtl b.x\nusemtl b.x\nf 2 3 5\n"
                            "usemtl a\nf 3 4 5\nusemtl my skin\nf 4 1 5\n",
                    "x.obj"),
            (Parts{{"default", 1}, {"a", 2}, {"b_x", 1}, {"a_2", 1}, {"my_skin", 1}}));
  // A material that holds no face is no part; no usemtl at all, or only unnamed ones: none.
  EXPECT_EQ(partsOf(verts + "usemtl unused\nusemtl used\nf 1 2 3 4\nusemtl trailing\n", "x.obj"),
            (Parts{{"used", 2}}));
  EXPECT_EQ(partsOf(verts + "f 1 2 3 4\n", "x.obj"), Parts{});
  EXPECT_EQ(partsOf(verts + "usemtl\nf 1 2 3 4\n", "x.obj"), Parts{});
  EXPECT_EQ(partsOf("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                    "property float y\nproperty float z\nelement face 1\n"
                    "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                    "3 0 1 2\n",
                    "x.ply"),
            Parts{});
}

TEST(MeshReadKnown, GltfPartsFollowThePrimitivesMaterials) {
  using Parts = std::vector<std::pair<std::string, size_t>>;
  TempDir dir;
  const TriMesh m = makeEllipsoid(4, 5, false);
  const size_t n = m.triangleCount();
  MeshWriteOptions wo;
  wo.parts = twoParts(n, 4);
  ASSERT_TRUE(writeMesh(dir.file("f.gltf"), m, wo).ok());
  const nlohmann::json original = nlohmann::json::parse(slurp(dir.file("f.gltf")));
  auto partsAfter = [&](auto edit) {
    nlohmann::json j = original;
    edit(j);
    return partsOf(j.dump(), "x.gltf");
  };
  EXPECT_EQ(partsAfter([](nlohmann::json&) {}), (Parts{{"skin", n - 4}, {"mouth_interior", 4}}));
  // Both primitives on one material: one run. An unnamed material is named by its index.
  EXPECT_EQ(partsAfter([](nlohmann::json& j) { j["meshes"][0]["primitives"][1]["material"] = 0; }),
            (Parts{{"skin", n}}));
  EXPECT_EQ(partsAfter([](nlohmann::json& j) { j["materials"][1].erase("name"); }),
            (Parts{{"skin", n - 4}, {"material_1", 4}}));
  // A primitive without a material gets glTF's default one, named `default`.
  nlohmann::json j = original;
  j["meshes"][0]["primitives"][1].erase("material");
  j["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {0.5, 2.0, -1.0, 1.0};
  Expected<MeshWithParts> r = readMeshWithPartsFromBytes(j.dump(), MeshFormat::Gltf, "x.gltf");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->parts.size(), 2u);
  EXPECT_EQ(r->parts[1].material.name, "default");
  EXPECT_EQ(r->parts[1].material.baseColor, glm::vec3(1.0f));
  EXPECT_EQ(r->parts[1].material.metallic, 1.0f);
  EXPECT_EQ(r->parts[1].material.roughness, 1.0f);
  // Colours out of [0, 1] are clamped; 0.5 linear is 0.7354 in sRGB.
  EXPECT_NEAR(r->parts[0].material.baseColor.r, 0.735357f, 1e-5f);
  EXPECT_EQ(r->parts[0].material.baseColor.g, 1.0f);
  EXPECT_EQ(r->parts[0].material.baseColor.b, 0.0f);
  // No materials at all: no parts.
  EXPECT_EQ(partsAfter([](nlohmann::json& j) {
              for (auto& p : j["meshes"][0]["primitives"]) p.erase("material");
              j.erase("materials");
            }),
            Parts{});
  // A material index past the list is an error naming the primitive.
  j = original;
  j["meshes"][0]["primitives"][1]["material"] = 7;
  r = readMeshWithPartsFromBytes(j.dump(), MeshFormat::Gltf, "x.gltf");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, StartsWith("x.gltf: "));
  EXPECT_THAT(r.error().message, HasSubstr("material"));
}

TEST(MeshReadKnown, OffWithCommentsColoursAndCountsOnTheHeaderLine) {
  TempDir dir;
  const std::string off =
      "COFF 4 4 6 # tetrahedron\n"
      "# vertices\n"
      "0 0 0 255 0 0\n10 0 0 0 255 0 255\n0 10 0\n0 0 10 0.5 0.5 0.5\n"
      "3 0 2 1\n3 0 1 3 255 255 255\n3 0 3 2\n3 1 2 3\n";
  Expected<TriMesh> m = readText(dir, "tetra.off", off);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->positions, kTetra);
  EXPECT_EQ(m->triangles, kTetraFaces);
  EXPECT_TRUE(m->normals.empty());
}

TEST(MeshReadKnown, NoffWithNormalsAndPolygon) {
  TempDir dir;
  const std::string off =
      "NOFF\n4 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n4 0 1 2 3\n";
  Expected<TriMesh> m = readText(dir, "quad.off", off);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->triangleCount(), 2u);
  ASSERT_EQ(m->normals.size(), 4u);
  EXPECT_EQ(m->normals[2], glm::vec3(0, 0, 1));
}

TEST(MeshReadKnown, AsciiPlyWithCommentsExtraPropertiesAndFaceColours) {
  TempDir dir;
  const std::string ply =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info nothing\r\n"
      "element vertex 4\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property double red\r\nproperty uchar quality\r\n"
      "element face 4\r\nproperty uchar intensity\r\nproperty list uchar int vertex_indices\r\n"
      "property float red\r\nend_header\r\n"
      "0 0 0 0.5 1\r\n10 0 0 0.25 2\r\n0 10 0 1 3\r\n0 0 10 0 4\r\n"
      "7 3 0 2 1 0.5\r\n7 3 0 1 3 0.5\r\n7 3 0 3 2 0.5\r\n7 3 1 2 3 0.5\r\n";
  ::testing::internal::CaptureStderr();
  Expected<TriMesh> m = readText(dir, "tetra.ply", ply);
  const std::string chatter = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->positions, kTetra);
  EXPECT_EQ(m->triangles, kTetraFaces);
  EXPECT_EQ(chatter, "") << "OpenMesh's messages must not reach the terminal";
}

std::string binaryPlyTetra(bool bigEndian, bool doubles, bool withNormals) {
  std::string s = std::string("ply\nformat ") +
                  (bigEndian ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" +
                  "comment binary test\nelement vertex 4\n";
  const char* t = doubles ? "double" : "float";
  s += std::string("property ") + t + " x\nproperty " + t + " y\nproperty " + t + " z\n";
  if (withNormals) s += "property float nx\nproperty float ny\nproperty float nz\n";
  s += "property uchar flags\nelement face 4\nproperty list uint8 uint32 vertex_indices\n"
       "property short tag\ncomment last line before the end\nend_header\n";
  for (const glm::vec3& p : kTetra) {
    for (int k = 0; k < 3; ++k) {
      if (doubles)
        put<double>(&s, p[k], bigEndian);
      else
        put<float>(&s, p[k], bigEndian);
    }
    if (withNormals) {
      const glm::vec3 n = glm::normalize(p - glm::vec3(2.5f));
      for (int k = 0; k < 3; ++k) put<float>(&s, n[k], bigEndian);
    }
    put<uint8_t>(&s, 9);
  }
  for (const auto& f : kTetraFaces) {
    put<uint8_t>(&s, 3);
    for (uint32_t v : f) put<uint32_t>(&s, v, bigEndian);
    put<int16_t>(&s, -7, bigEndian);
  }
  return s;
}

TEST(MeshReadKnown, BinaryPlyLittleAndBigEndianFloatAndDouble) {
  TempDir dir;
  for (bool big : {false, true})
    for (bool doubles : {false, true}) {
      SCOPED_TRACE(std::string(big ? "big" : "little") + (doubles ? " double" : " float"));
      Expected<TriMesh> m = readText(dir, "tetra.ply", binaryPlyTetra(big, doubles, true));
      ASSERT_TRUE(m.ok()) << m.error().message;
      EXPECT_EQ(m->positions, kTetra);
      EXPECT_EQ(m->triangles, kTetraFaces);
      ASSERT_EQ(m->normals.size(), 4u);
      EXPECT_NEAR(glm::length(m->normals[1] - glm::normalize(kTetra[1] - glm::vec3(2.5f))), 0.0f,
                  1e-7f);
    }
}

TEST(MeshReadKnown, AsciiStlWithNamedSolidsAndMixedCase) {
  TempDir dir;
  std::string stl = "solid outer_shell\n";  // "outer" in a name once confused OpenMesh
  const auto facets = tetraFacets();
  for (size_t f = 0; f < facets.size(); ++f) {
    if (f == 2) stl += "endsolid outer_shell\nSOLID second\n";
    stl += "  FACET NORMAL 0 0 0\n    OUTER LOOP\n";
    for (const glm::vec3& p : facets[f])
      stl += "      VERTEX " + std::to_string(p.x) + " " + std::to_string(p.y) + " " +
             std::to_string(p.z) + "\n";
    stl += "    ENDLOOP\n  ENDFACET\n";
  }
  stl += "ENDSOLID second\n";
  Expected<TriMesh> m = readText(dir, "tetra.stl", stl);
  ASSERT_TRUE(m.ok()) << m.error().message;
  TriMesh expected{kTetra, {}, {}, kTetraFaces};
  EXPECT_EQ(m->vertexCount(), 4u);  // corners merged by position
  EXPECT_EQ(positionTriangles(*m), positionTriangles(expected));
}

TEST(MeshReadKnown, BinaryStlEvenWhenTheHeaderSaysSolid) {
  TempDir dir;
  std::string stl = binaryStl(tetraFacets(), 4);
  stl.replace(0, 6, "solid ");
  Expected<TriMesh> m = readText(dir, "tetra.stl", stl);
  ASSERT_TRUE(m.ok()) << m.error().message;
  TriMesh expected{kTetra, {}, {}, kTetraFaces};
  EXPECT_EQ(positionTriangles(*m), positionTriangles(expected));
}

TEST(MeshReadKnown, EmbeddedGltfAppliesNodeTransformsAndConvertsMetres) {
  TempDir dir;
  std::string buffer = tetraBufferMetres();
  for (const auto& f : kTetraFaces)
    for (uint32_t v : f) put<uint8_t>(&buffer, uint8_t(v));
  nlohmann::json j = tetraGltfJson(5121, 48, 12, buffer.size());
  j["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(buffer);
  j["nodes"] = {{{"children", {1}}, {"translation", {0.1, 0.0, 0.0}}},
                {{"mesh", 0}, {"scale", {2.0, 2.0, 2.0}}}};
  j["scenes"] = {{{"nodes", {0}}}};
  j["scene"] = 0;
  Expected<TriMesh> m = readText(dir, "tetra.gltf", j.dump());
  ASSERT_TRUE(m.ok()) << m.error().message;
  ASSERT_EQ(m->vertexCount(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    const glm::vec3 expected = kTetra[i] * 2.0f + glm::vec3(100.0f, 0.0f, 0.0f);
    EXPECT_NEAR(glm::length(m->positions[i] - expected), 0.0f, 1e-4f) << i;
  }
  EXPECT_EQ(m->triangles, kTetraFaces);
  EXPECT_GT(signedVolume(*m), 0.0);
  ASSERT_EQ(m->normals.size(), 4u);  // computed: the file has none
}

TEST(MeshReadKnown, GlbWithUint16IndicesTwoPrimitivesAndAMirroringNode) {
  TempDir dir;
  std::string bin = tetraBufferMetres();
  for (const auto& f : kTetraFaces)
    for (uint32_t v : f) put<uint16_t>(&bin, uint16_t(v));
  nlohmann::json j = tetraGltfJson(5123, 48, 24, bin.size());
  j["bufferViews"][1]["byteLength"] = 12;  // first two triangles
  j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 60}, {"byteLength", 12}});
  j["accessors"][1]["count"] = 6;
  j["accessors"].push_back(
      {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}});
  j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"indices", 2}});
  j["meshes"][0]["primitives"].push_back(
      {{"attributes", {{"POSITION", 0}}}, {"mode", 0}});  // points
  j["nodes"] = {{{"mesh", 0}, {"scale", {-1.0, 1.0, 1.0}}}};
  j["scenes"] = {{{"nodes", {0}}}};
  Expected<TriMesh> m = readText(dir, "tetra.glb", glb(j.dump(), bin));
  ASSERT_TRUE(m.ok()) << m.error().message;
  // Both triangle primitives name the same POSITION accessor: one set of vertices.
  EXPECT_EQ(m->vertexCount(), 4u);
  EXPECT_EQ(m->triangleCount(), 4u);
  for (size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(glm::length(m->positions[i] - kTetra[i] * glm::vec3(-1, 1, 1)), 0.0f, 1e-5f);
  // Mirroring flips the winding; the reader flips it back so the surface still faces out.
  EXPECT_GT(signedVolume(*m), 0.0);
}

TEST(MeshReadKnown, GltfExternalBufferBesideTheFileButNotFromBytes) {
  TempDir dir;
  std::string buffer = tetraBufferMetres();
  for (const auto& f : kTetraFaces)
    for (uint32_t v : f) put<uint8_t>(&buffer, uint8_t(v));
  nlohmann::json j = tetraGltfJson(5121, 48, 12, buffer.size());
  j["buffers"][0]["uri"] = "tetra.bin";
  writeBytes(dir.file("tetra.bin"), buffer);
  Expected<TriMesh> m = readText(dir, "tetra.gltf", j.dump());
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->triangles, kTetraFaces);
  EXPECT_NEAR(m->positions[3].z, 10.0f, 1e-5f);
  // Bytes carry no directory: an external URI must not be looked up anywhere.
  Expected<TriMesh> fromBytes = readMeshFromBytes(j.dump(), MeshFormat::Gltf, "memory.gltf");
  ASSERT_FALSE(fromBytes.ok());
  EXPECT_THAT(fromBytes.error().message, StartsWith("memory.gltf: "));
  EXPECT_THAT(fromBytes.error().message, HasSubstr("tetra.bin"));
}

// ------------------------------------------------------------------------------ errors

TEST(MeshReadErrors, MissingDirectoryEmptyAndUnknownExtension) {
  TempDir dir;
  expectError(readMesh(dir.file("absent.obj")), dir.file("absent.obj"), "no such file");
  fs::create_directories(dir.file("folder.ply"));
  expectError(readMesh(dir.file("folder.ply")), dir.file("folder.ply"), "is a directory");
  for (const char* name :
       {"empty.obj", "empty.ply", "empty.off", "empty.stl", "empty.gltf", "empty.glb"})
    expectError(readText(dir, name, ""), dir.file(name), "empty");
  expectError(readText(dir, "face.fbx", "v 0 0 0\n"), dir.file("face.fbx"), "unknown mesh format");
}

struct BadFile {
  std::string name;
  std::string bytes;
  std::string problem;
};

std::vector<BadFile> badFiles() {
  const std::string tetraObj = "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 10\n";
  const std::string offHead = "OFF\n4 4 6\n0 0 0\n10 0 0\n0 10 0\n0 0 10\n";
  const std::string plyAsciiHead =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n";
  std::string plyBin = binaryPlyTetra(false, false, false);
  std::string plyBinBadIndex = plyBin;
  plyBinBadIndex[plyBinBadIndex.size() - 2 - 4] = 9;  // last corner of the last face
  std::string plyBinNan = plyBin;
  {
    const size_t body = plyBin.find("end_header\n") + 11;
    const float nan = std::nanf("");
    std::memcpy(&plyBinNan[body + 13 + 4], &nan, 4);  // vertex 1, y
  }
  const float inf = INFINITY;
  std::vector<std::array<glm::vec3, 3>> infFacets = tetraFacets();
  infFacets[1][2].x = inf;
  std::vector<std::array<glm::vec3, 3>> degenerate = tetraFacets();
  degenerate[3][2] = degenerate[3][0];
  std::string stlSizeMismatch = binaryStl(tetraFacets(), 4);
  stlSizeMismatch.resize(stlSizeMismatch.size() - 7);

  std::string gltfBuffer = tetraBufferMetres();
  for (const auto& f : kTetraFaces)
    for (uint32_t v : f) put<uint8_t>(&gltfBuffer, uint8_t(v == 3 ? 7 : v));
  nlohmann::json badIndex = tetraGltfJson(5121, 48, 12, gltfBuffer.size());
  badIndex["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(gltfBuffer);
  std::string nanBuffer = tetraBufferMetres();
  const float nan = std::nanf("");
  std::memcpy(&nanBuffer[16], &nan, 4);
  for (const auto& f : kTetraFaces)
    for (uint32_t v : f) put<uint8_t>(&nanBuffer, uint8_t(v));
  nlohmann::json nanGltf = tetraGltfJson(5121, 48, 12, nanBuffer.size());
  nanGltf["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(nanBuffer);
  nlohmann::json pointsOnly = tetraGltfJson(5121, 48, 12, nanBuffer.size());
  pointsOnly["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(nanBuffer);
  pointsOnly["meshes"][0]["primitives"][0]["mode"] = 0;
  nlohmann::json shortView = badIndex;
  shortView["accessors"][1]["count"] = 30;
  nlohmann::json external = badIndex;
  external["buffers"][0]["uri"] = "tetra.bin";
  std::string truncatedGlb = glb(badIndex.dump(), "");
  truncatedGlb.resize(truncatedGlb.size() / 2);

  return {
      // Truncated or garbled.
      {"cut.off", offHead + "3 0 2 1\n3 0 1", "truncated"},
      {"cut_vertices.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n", "truncated"},
      {"garbled.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", "not a number"},
      {"notoff.off", "PLY\n3 1 0\n", "not an OFF file"},
      {"binary.off", "OFF BINARY\n", "binary OFF is not supported"},
      {"cut.obj", tetraObj + "f 1 2 3\nf 1 2", "at least 3"},
      {"garbled.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2/x 3\n", "bad texture coordinate index"},
      {"short_vertex.obj", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "needs x, y and z"},
      {"cut_header.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n",
       "end_header"},
      {"cut_body.ply", plyAsciiHead + "0 0 0\n10 0 0\n0 10 0\n0 0 10\n3 0 2 1\n3 0 1", "truncated"},
      {"cut_binary.ply", plyBin.substr(0, plyBin.size() - 5), "truncated"},
      {"garbled.ply", "ply\nformat ascii 1.0\nelement vertex 1\nbanana x\nend_header\n",
       "unknown PLY header keyword"},
      {"notply.ply", "PLX\nformat ascii 1.0\n", "not a PLY file"},
      {"list_in_vertex.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n",
       "lacks one of the properties x, y, z"},
      {"cut.stl", stlSizeMismatch, "truncated or garbled binary STL"},
      {"tiny.stl", "\x01\x02garbage", "truncated or not STL"},
      {"cut_ascii.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n",
       "truncated"},
      {"garbled_ascii.stl",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvortex 0 1 0\n",
       "expected 'vertex'"},
      {"garbled.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [", "not valid glTF"},
      {"garbled.glb", "glTF\x02\x00\x00\x00 not really", "not valid glTF"},
      {"cut.glb", truncatedGlb, "not valid glTF"},
      {"short_view.gltf", shortView.dump(), "reads past the end"},
      {"external.gltf", external.dump(), "not valid glTF"},
      // No faces.
      {"nofaces.obj", tetraObj, "no faces"},
      {"nofaces.off", "OFF\n4 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n", "no faces"},
      {"nofaces.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 "
       "0\n",
       "no faces"},
      {"nofaces.stl", binaryStl({}, 0), "no faces"},
      {"nofaces_ascii.stl", "solid empty\nendsolid empty\n", "no faces"},
      {"points.gltf", pointsOnly.dump(), "no faces"},
      // Non-finite coordinates.
      {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "non-finite"},
      {"huge.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", "non-finite"},
      {"inf.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 -inf 0\n3 0 1 2\n", "non-finite"},
      {"nan.ply", plyBinNan, "non-finite"},
      {"nan_ascii.ply",
       plyAsciiHead + "0 0 0\n10 0 0\n0 NaN 0\n0 0 10\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
       "non-finite"},
      {"inf.stl", binaryStl(infFacets, 4), "non-finite"},
      {"nan.gltf", nanGltf.dump(), "non-finite"},
      // Indices out of range.
      {"range.obj", tetraObj + "f 1 2 5\n", "index out of range"},
      {"range_negative.obj", tetraObj + "f 1 2 -7\n", "only 4 precede it"},
      {"zero.obj", tetraObj + "f 0 1 2\n", "index 0"},
      {"range_normal.obj", tetraObj + "vn 0 0 1\nf 1//1 2//2 3//1\n", "index out of range"},
      {"range.off", offHead + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 4\n", "index out of range"},
      {"range.ply",
       plyAsciiHead + "0 0 0\n10 0 0\n0 10 0\n0 0 10\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 4\n",
       "index out of range"},
      {"range_binary.ply", plyBinBadIndex, "index out of range"},
      {"range.gltf", badIndex.dump(), "index out of range"},
      // Repeated corners and degenerate facets (OpenMesh would drop them silently).
      {"repeat.obj", tetraObj + "f 1 2 2\n", "twice"},
      {"repeat.off", offHead + "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 1 3\n", "twice"},
      {"degenerate.stl", binaryStl(degenerate, 4), "degenerate"},
  };
}

TEST(MeshReadErrors, EveryBadFileNamesThePathAndTheProblem) {
  TempDir dir;
  for (const BadFile& bad : badFiles()) {
    SCOPED_TRACE(bad.name);
    expectError(readText(dir, bad.name, bad.bytes), dir.file(bad.name), bad.problem);
  }
}

TEST(MeshReadErrors, NonManifoldIsAnErrorUnlessAllowedAndThenNoFaceIsDropped) {
  TempDir dir;
  // Three triangles on one edge (a "fin"): OpenMesh's own importer would drop the third.
  const std::string fin =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
  const std::string finOff =
      "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  const std::string finPly =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float "
      "z\n"
      "element face 3\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  std::vector<std::array<glm::vec3, 3>> finFacets = {
      {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)},
      {glm::vec3(1, 0, 0), glm::vec3(0, 0, 0), glm::vec3(0, -1, 0)},
      {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 0, 1)}};
  const std::vector<std::pair<std::string, std::string>> files = {
      {"fin.obj", fin},
      {"fin.off", finOff},
      {"fin.ply", finPly},
      {"fin.stl", binaryStl(finFacets, 3)}};
  for (const auto& [name, bytes] : files) {
    SCOPED_TRACE(name);
    expectError(readText(dir, name, bytes), dir.file(name), "not manifold");
    Expected<TriMesh> lenient = readMesh(dir.file(name), MeshReadOptions{false, {}});
    ASSERT_TRUE(lenient.ok()) << lenient.error().message;
    EXPECT_EQ(lenient->triangleCount(), 3u);
    EXPECT_EQ(lenient->vertexCount(), 5u);
  }
}

TEST(MeshWriteErrors, BadMeshMissingDirectoryAndUnknownExtensionLeaveNoFiles) {
  TempDir dir;
  const TriMesh good = makeEllipsoid(4, 5, false);
  TriMesh bad = good;
  bad.triangles[2][1] = 999;
  Status st = writeMesh(dir.file("bad.obj"), bad);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, StartsWith(dir.file("bad.obj").string()));
  EXPECT_THAT(st.error().message, HasSubstr("uses vertex 999"));
  TriMesh nanMesh = good;
  nanMesh.positions[1].y = std::nanf("");
  st = writeMesh(dir.file("nan.glb"), nanMesh);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("non-finite"));
  st = writeMesh(dir.file("no/such/dir/f.ply"), good);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("does not exist"));
  st = writeMesh(dir.file("f.3ds"), good);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message, HasSubstr("unknown mesh format"));
  EXPECT_TRUE(fs::is_empty(dir.path())) << "failed writes must leave nothing behind";
}

TEST(MeshWriteErrors, AFailedWriteLeavesTheOldFileIntact) {
  TempDir dir;
  const TriMesh good = makeEllipsoid(4, 5, false);
  ASSERT_TRUE(writeMesh(dir.file("keep.off"), good).ok());
  const std::string before = slurp(dir.file("keep.off"));
  TriMesh bad = good;
  bad.positions[0].x = INFINITY;
  ASSERT_FALSE(writeMesh(dir.file("keep.off"), bad).ok());
  EXPECT_EQ(slurp(dir.file("keep.off")), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

// ------------------------------------------------------------------------------ robustness

// Cuts and corrupts valid files of every kind: each read must return a mesh that passes
// checkMesh or an error naming the source, never crash (this suite also runs under ASan).
TEST(MeshReadRobustness, CutAndCorruptedFilesNeverCrash) {
  const TriMesh mesh = makeEllipsoid(4, 5, true);
  std::vector<std::pair<MeshFormat, std::string>> samples;
  for (MeshFormat f : {MeshFormat::Obj, MeshFormat::Ply, MeshFormat::Off, MeshFormat::Stl,
                       MeshFormat::Gltf, MeshFormat::Glb})
    for (bool binary : {true, false}) {
      MeshWriteOptions wo;
      wo.binary = binary;
      Expected<std::string> bytes = writeMeshToBytes(mesh, f, "sample", wo);
      ASSERT_TRUE(bytes.ok()) << bytes.error().message;
      samples.emplace_back(f, *bytes);
    }
  uint32_t rng = 12345;
  auto next = [&] { return rng = rng * 1664525u + 1013904223u; };
  size_t reads = 0, accepted = 0;
  for (const auto& [format, bytes] : samples) {
    const std::string name = std::string("sample.") + meshFormatExtension(format);
    std::vector<std::string> variants;
    for (size_t cut = 1; cut < bytes.size(); cut += std::max<size_t>(1, bytes.size() / 40))
      variants.push_back(bytes.substr(0, cut));
    for (int k = 0; k < 60; ++k) {
      std::string v = bytes;
      for (int flips = 0; flips < 1 + k % 3; ++flips) {
        const size_t at = next() % v.size();
        v[at] = char(k % 2 ? next() & 0xFF : "0123456789-.e \n/#"[next() % 17]);
      }
      variants.push_back(std::move(v));
    }
    for (const std::string& v : variants) {
      Expected<TriMesh> r = readMeshFromBytes(v, format, name, MeshReadOptions{false, {}});
      ++reads;
      if (r.ok()) {
        ++accepted;
        EXPECT_TRUE(checkMesh(*r, MeshCheckOptions{false, false}).ok());
      } else {
        EXPECT_THAT(r.error().message, StartsWith(name));
      }
    }
  }
  EXPECT_GT(reads, 500u);
  EXPECT_LT(accepted, reads);
}

TEST(MeshReadRobustness, ConcurrentReadsOfEveryFormatAgree) {
  const TriMesh mesh = makeEllipsoid(6, 9, true);
  std::vector<std::pair<MeshFormat, std::string>> samples;
  for (MeshFormat f : {MeshFormat::Obj, MeshFormat::Ply, MeshFormat::Off, MeshFormat::Stl,
                       MeshFormat::Gltf, MeshFormat::Glb})
    samples.emplace_back(f, *writeMeshToBytes(mesh, f, "sample"));
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 5; ++round)
        for (size_t s = 0; s < samples.size(); ++s) {
          const auto& [format, bytes] = samples[(s + t) % samples.size()];
          Expected<TriMesh> r = readMeshFromBytes(bytes, format, "sample");
          if (!r.ok() || r->triangleCount() != mesh.triangleCount()) ++failures;
        }
    });
  for (std::thread& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0);
}

// The libFuzzer seeds must be valid files, or the fuzzers start from error paths only.
TEST(MeshReadRobustness, FuzzSeedCorpusFilesAllRead) {
  const fs::path corpus = fs::path(MIMIC_SOURCE_DIR) / "tools" / "fuzz" / "corpus";
  size_t files = 0;
  for (const char* target :
       {"mesh_obj_fuzz", "mesh_off_fuzz", "mesh_ply_fuzz", "mesh_stl_fuzz", "mesh_gltf_fuzz"}) {
    ASSERT_TRUE(fs::is_directory(corpus / target)) << corpus / target;
    for (const auto& entry : fs::directory_iterator(corpus / target)) {
      ++files;
      Expected<TriMesh> m = readMesh(entry.path(), MeshReadOptions{false, {}});
      EXPECT_TRUE(m.ok()) << entry.path() << ": " << (m ? "" : m.error().message);
    }
  }
  EXPECT_GE(files, 10u);
}

// The check that OpenMesh's result matches Mimic's own reading must be live: feed the reader
// prepared data whose expectations disagree with its bytes.
TEST(MeshReadRobustness, DisagreementWithOpenMeshIsReported) {
  const std::string off =
      "OFF\n4 4 6\n0 0 0\n10 0 0\n0 10 0\n0 0 10\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  Expected<detail::PreparedMesh> prepared = detail::prepareOff(off);
  ASSERT_TRUE(prepared.ok()) << prepared.error().message;
  ASSERT_TRUE(detail::readWithOpenMesh(*prepared, MeshFormat::Off).ok());
  detail::PreparedMesh movedVertex = *prepared;
  movedVertex.positions[2].y = 11.0f;
  Expected<TriMesh> r = detail::readWithOpenMesh(movedVertex, MeshFormat::Off);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("misread"));
  EXPECT_THAT(r.error().message, HasSubstr("vertex 2"));
  detail::PreparedMesh otherFaces = *prepared;
  otherFaces.polygonHash ^= 1;
  r = detail::readWithOpenMesh(otherFaces, MeshFormat::Off);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("faces differ"));
  detail::PreparedMesh moreFaces = *prepared;
  moreFaces.faceCount = 5;
  r = detail::readWithOpenMesh(moreFaces, MeshFormat::Off);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().message, HasSubstr("4 of the 5 faces"));
}

// ------------------------------------------------------------------------------ validator

// Runs Khronos' glTF validator (tools/gltf-validator, installed by tools/install-deps.sh).
TEST(GltfValidator, MimicsGltfAndGlbHaveNoErrors) {
  const fs::path toolDir = fs::path(MIMIC_SOURCE_DIR) / "tools" / "gltf-validator";
  const fs::path script = toolDir / "validate.js";
  ASSERT_TRUE(fs::exists(script)) << script;
  ASSERT_EQ(std::system("command -v node > /dev/null 2>&1"), 0)
      << "node is not installed: run tools/install-deps.sh";
  ASSERT_TRUE(fs::exists(toolDir / "node_modules" / "gltf-validator"))
      << "the gltf-validator npm package is missing: run tools/install-deps.sh";

  TempDir dir;
  const TriMesh mesh = makeEllipsoid(10, 16, true);
  for (const char* name : {"face.glb", "face.gltf"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(writeMesh(dir.file(name), mesh).ok());
    const std::string cmd = "node '" + script.string() + "' '" + dir.file(name).string() + "' 2>&1";
    FILE* pipe = ::popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string output;
    char buf[512];
    while (size_t n = std::fread(buf, 1, sizeof buf, pipe)) output.append(buf, n);
    const int status = ::pclose(pipe);
    ASSERT_TRUE(WIFEXITED(status)) << output;
    EXPECT_EQ(WEXITSTATUS(status), 0) << output;
    EXPECT_THAT(output, HasSubstr("\"numErrors\":0")) << output;
    EXPECT_THAT(output, HasSubstr("\"numWarnings\":0")) << output;
  }
}

}  // namespace
}  // namespace mimic

namespace mimic {
namespace {

// Found by mesh_stl_fuzz: corners a denormal apart merged non-transitively, so a file that read
// did not read back once written. Tiny coordinates now read as 0.
TEST(MeshReadStl, TinyCoordinatesReadAsZeroAndRoundTrip) {
  TriMesh m;
  const float tiny = 5.6e-45f;  // a denormal
  m.positions = {{0, 0, 0}, {1, 0, tiny}, {0, 1, 0}, {tiny, tiny, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  Expected<std::string> bytes = writeMeshToBytes(m, MeshFormat::Stl, "tiny.stl");
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  Expected<TriMesh> back = readMeshFromBytes(*bytes, MeshFormat::Stl, "tiny.stl");
  ASSERT_TRUE(back.ok()) << back.error().message;
  for (const glm::vec3& p : back->positions)
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(p[c] == 0.0f || std::fabs(p[c]) >= 1e-30f);
  Expected<std::string> again = writeMeshToBytes(*back, MeshFormat::Stl, "tiny.stl");
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(readMeshFromBytes(*again, MeshFormat::Stl, "tiny.stl").ok());
}

}  // namespace
}  // namespace mimic
