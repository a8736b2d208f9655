// OBJ, OFF, PLY and STL through OpenMesh's readers and writers, on bytes that
// mesh_io_prepare.cpp has already checked. OpenMesh sees Mimic's data through its
// BaseImporter/BaseExporter interfaces rather than through an OpenMesh mesh, because an
// OpenMesh half-edge mesh cannot hold non-manifold faces (its importer drops them).

#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/exporter/BaseExporter.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/IO/reader/OBJReader.hh>
#include <OpenMesh/Core/IO/reader/PLYReader.hh>
#include <OpenMesh/Core/IO/reader/STLReader.hh>
#include <OpenMesh/Core/IO/writer/OBJWriter.hh>
#include <OpenMesh/Core/IO/writer/OFFWriter.hh>
#include <OpenMesh/Core/IO/writer/PLYWriter.hh>
#include <OpenMesh/Core/IO/writer/STLWriter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "mesh_io_detail.h"

namespace mimic::detail {
namespace {

namespace om = OpenMesh;
namespace omio = OpenMesh::IO;

// Float digits that read back bit-identical (std::numeric_limits<float>::max_digits10).
constexpr std::streamsize kFloatDigits = 9;

// Holds OpenMesh for one call: its reader and writer singletons keep per-file state, so calls
// are serialised; and its omerr/omlog/omout chatter is switched off, since Mimic reports
// problems itself. (Redirecting it instead would need mostream::disconnect, which leaks.)
class OpenMeshSession {
 public:
  OpenMeshSession() : lock_(mutex()) {
    for (int i = 0; i < 3; ++i) {
      streams_[i]->flush();
      wasEnabled_[i] = streams_[i]->is_enabled();
      streams_[i]->disable();
    }
  }
  ~OpenMeshSession() {
    for (int i = 0; i < 3; ++i) {
      streams_[i]->flush();
      if (wasEnabled_[i]) streams_[i]->enable();
    }
  }
  OpenMeshSession(const OpenMeshSession&) = delete;
  OpenMeshSession& operator=(const OpenMeshSession&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  om::mostream* streams_[3] = {&omerr(), &omlog(), &omout()};
  bool wasEnabled_[3] = {};
};

// Collects what an OpenMesh reader finds into plain arrays, checking every handle it is given.
class CollectingImporter : public omio::BaseImporter {
 public:
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;
  std::vector<char> hasNormal, hasUv;
  std::vector<std::vector<uint32_t>> polygons;
  std::string error;  // first bad call

  om::VertexHandle add_vertex(const om::Vec3f& p) override {
    positions.emplace_back(p[0], p[1], p[2]);
    normals.emplace_back(0.0f);
    uvs.emplace_back(0.0f);
    hasNormal.push_back(0);
    hasUv.push_back(0);
    return om::VertexHandle(static_cast<int>(positions.size() - 1));
  }
  om::VertexHandle add_vertex() override { return add_vertex(om::Vec3f(0.0f, 0.0f, 0.0f)); }
  om::HalfedgeHandle add_edge(om::VertexHandle, om::VertexHandle) override {
    return om::HalfedgeHandle();
  }
  om::FaceHandle add_face(const VHandles& corners) override {
    std::vector<uint32_t> polygon;
    polygon.reserve(corners.size());
    for (const om::VertexHandle& vh : corners) {
      if (!valid(vh)) {
        fail("face " + std::to_string(polygons.size()) + " uses vertex " +
             std::to_string(vh.idx()) + " of " + std::to_string(positions.size()));
        return om::FaceHandle();
      }
      polygon.push_back(static_cast<uint32_t>(vh.idx()));
    }
    if (polygon.size() < 3) {
      fail("face " + std::to_string(polygons.size()) + " has fewer than 3 corners");
      return om::FaceHandle();
    }
    polygons.push_back(std::move(polygon));
    return om::FaceHandle(static_cast<int>(polygons.size() - 1));
  }
  om::FaceHandle add_face(om::HalfedgeHandle) override { return om::FaceHandle(); }
  void set_point(om::VertexHandle vh, const om::Vec3f& p) override {
    if (valid(vh)) positions[vh.idx()] = glm::vec3(p[0], p[1], p[2]);
  }
  void set_normal(om::VertexHandle vh, const om::Vec3f& n) override {
    if (!valid(vh)) return;
    normals[vh.idx()] = glm::vec3(n[0], n[1], n[2]);
    hasNormal[vh.idx()] = 1;
  }
  void set_normal(om::VertexHandle vh, const om::Vec3d& n) override {
    set_normal(vh, om::Vec3f(float(n[0]), float(n[1]), float(n[2])));
  }
  void set_texcoord(om::VertexHandle vh, const om::Vec2f& t) override {
    if (!valid(vh)) return;
    uvs[vh.idx()] = glm::vec2(t[0], t[1]);
    hasUv[vh.idx()] = 1;
  }
  void set_texcoord(om::VertexHandle, const om::Vec3f&) override {}  // 3D texcoords: unused
  size_t n_vertices() const override { return positions.size(); }
  size_t n_faces() const override { return polygons.size(); }
  size_t n_edges() const override { return 0; }
  // Declared counts come from the file; Mimic grows as data actually arrives.
  void reserve(unsigned int, unsigned int, unsigned int) override {}

  // Attributes a TriMesh does not hold.
  void add_face_texcoords(om::FaceHandle, om::VertexHandle,
                          const std::vector<om::Vec2f>&) override {}
  void add_face_texcoords(om::FaceHandle, om::VertexHandle,
                          const std::vector<om::Vec3f>&) override {}
  void set_face_texindex(om::FaceHandle, int) override {}
  void set_halfedge(om::VertexHandle, om::HalfedgeHandle) override {}
  void set_color(om::VertexHandle, const om::Vec3uc&) override {}
  void set_color(om::VertexHandle, const om::Vec4uc&) override {}
  void set_color(om::VertexHandle, const om::Vec3f&) override {}
  void set_color(om::VertexHandle, const om::Vec4f&) override {}
  void set_status(om::VertexHandle, const om::Attributes::StatusInfo&) override {}
  void set_next(om::HalfedgeHandle, om::HalfedgeHandle) override {}
  void set_face(om::HalfedgeHandle, om::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(om::HalfedgeHandle, const om::Vec2f&) override {}
  void set_texcoord(om::HalfedgeHandle, const om::Vec3f&) override {}
  void set_status(om::HalfedgeHandle, const om::Attributes::StatusInfo&) override {}
  void set_color(om::EdgeHandle, const om::Vec3uc&) override {}
  void set_color(om::EdgeHandle, const om::Vec4uc&) override {}
  void set_color(om::EdgeHandle, const om::Vec3f&) override {}
  void set_color(om::EdgeHandle, const om::Vec4f&) override {}
  void set_status(om::EdgeHandle, const om::Attributes::StatusInfo&) override {}
  void set_normal(om::FaceHandle, const om::Vec3f&) override {}
  void set_normal(om::FaceHandle, const om::Vec3d&) override {}
  void set_color(om::FaceHandle, const om::Vec3uc&) override {}
  void set_color(om::FaceHandle, const om::Vec4uc&) override {}
  void set_color(om::FaceHandle, const om::Vec3f&) override {}
  void set_color(om::FaceHandle, const om::Vec4f&) override {}
  void set_status(om::FaceHandle, const om::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  bool valid(om::VertexHandle vh) const {
    return vh.idx() >= 0 && static_cast<size_t>(vh.idx()) < positions.size();
  }
  void fail(const std::string& what) {
    if (error.empty()) error = what;
  }
};

// Presents a TriMesh (with complete normals) to OpenMesh's writers.
class TriMeshExporter : public omio::BaseExporter {
 public:
  explicit TriMeshExporter(const TriMesh& mesh) : mesh_(mesh) {
    faceNormals_.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
      const glm::vec3 n = glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                                     mesh.positions[t[2]] - mesh.positions[t[0]]);
      const float len = glm::length(n);
      faceNormals_.push_back(len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f));
    }
    std::vector<uint64_t> edges;
    edges.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) {
        const uint64_t a = t[k], b = t[(k + 1) % 3];
        edges.push_back(a < b ? (a << 32) | b : (b << 32) | a);
      }
    std::sort(edges.begin(), edges.end());
    edgeCount_ = size_t(std::unique(edges.begin(), edges.end()) - edges.begin());
  }

  om::Vec3f point(om::VertexHandle vh) const override { return vec(mesh_.positions, vh); }
  om::Vec3d pointd(om::VertexHandle vh) const override { return om::Vec3d(point(vh)); }
  bool is_point_double() const override { return false; }
  om::Vec3f normal(om::VertexHandle vh) const override { return vec(mesh_.normals, vh); }
  om::Vec3d normald(om::VertexHandle vh) const override { return om::Vec3d(normal(vh)); }
  bool is_normal_double() const override { return false; }
  om::Vec2f texcoord(om::VertexHandle vh) const override {
    if (!inRange(vh.idx(), mesh_.uvs.size())) return om::Vec2f(0.0f, 0.0f);
    const glm::vec2& t = mesh_.uvs[vh.idx()];
    return om::Vec2f(t.x, t.y);
  }
  om::Vec2f texcoord(om::HalfedgeHandle) const override { return om::Vec2f(0.0f, 0.0f); }
  unsigned int get_vhandles(om::FaceHandle fh, std::vector<om::VertexHandle>& out) const override {
    out.clear();
    if (!inRange(fh.idx(), mesh_.triangles.size())) return 0;
    for (uint32_t v : mesh_.triangles[fh.idx()]) out.emplace_back(static_cast<int>(v));
    return 3;
  }
  om::HalfedgeHandle getHeh(om::FaceHandle, om::VertexHandle) const override {
    return om::HalfedgeHandle();
  }
  unsigned int get_face_texcoords(std::vector<om::Vec2f>& out) const override {
    out.clear();
    return 0;
  }
  om::Vec3f normal(om::FaceHandle fh) const override {
    if (!inRange(fh.idx(), faceNormals_.size())) return om::Vec3f(0.0f, 0.0f, 0.0f);
    const glm::vec3& n = faceNormals_[fh.idx()];
    return om::Vec3f(n.x, n.y, n.z);
  }
  om::Vec3d normald(om::FaceHandle fh) const override { return om::Vec3d(normal(fh)); }
  const om::BaseKernel* kernel() override { return &noProperties_; }
  size_t n_vertices() const override { return mesh_.positions.size(); }
  size_t n_faces() const override { return mesh_.triangles.size(); }
  size_t n_edges() const override { return edgeCount_; }
  bool is_triangle_mesh() const override { return true; }
  bool has_vertex_normals() const override { return true; }
  bool has_vertex_texcoords() const override { return !mesh_.uvs.empty(); }
  bool has_face_normals() const override { return true; }

  // Colours and status: a TriMesh has none.
  om::Vec3uc color(om::VertexHandle) const override { return om::Vec3uc(0, 0, 0); }
  om::Vec4uc colorA(om::VertexHandle) const override { return om::Vec4uc(0, 0, 0, 255); }
  om::Vec3ui colori(om::VertexHandle) const override { return om::Vec3ui(0, 0, 0); }
  om::Vec4ui colorAi(om::VertexHandle) const override { return om::Vec4ui(0, 0, 0, 255); }
  om::Vec3f colorf(om::VertexHandle) const override { return om::Vec3f(0, 0, 0); }
  om::Vec4f colorAf(om::VertexHandle) const override { return om::Vec4f(0, 0, 0, 1); }
  om::Attributes::StatusInfo status(om::VertexHandle) const override { return {}; }
  om::Vec3uc color(om::FaceHandle) const override { return om::Vec3uc(0, 0, 0); }
  om::Vec4uc colorA(om::FaceHandle) const override { return om::Vec4uc(0, 0, 0, 255); }
  om::Vec3ui colori(om::FaceHandle) const override { return om::Vec3ui(0, 0, 0); }
  om::Vec4ui colorAi(om::FaceHandle) const override { return om::Vec4ui(0, 0, 0, 255); }
  om::Vec3f colorf(om::FaceHandle) const override { return om::Vec3f(0, 0, 0); }
  om::Vec4f colorAf(om::FaceHandle) const override { return om::Vec4f(0, 0, 0, 1); }
  om::Attributes::StatusInfo status(om::FaceHandle) const override { return {}; }
  om::Vec3uc color(om::EdgeHandle) const override { return om::Vec3uc(0, 0, 0); }
  om::Vec4uc colorA(om::EdgeHandle) const override { return om::Vec4uc(0, 0, 0, 255); }
  om::Vec3ui colori(om::EdgeHandle) const override { return om::Vec3ui(0, 0, 0); }
  om::Vec4ui colorAi(om::EdgeHandle) const override { return om::Vec4ui(0, 0, 0, 255); }
  om::Vec3f colorf(om::EdgeHandle) const override { return om::Vec3f(0, 0, 0); }
  om::Vec4f colorAf(om::EdgeHandle) const override { return om::Vec4f(0, 0, 0, 1); }
  om::Attributes::StatusInfo status(om::EdgeHandle) const override { return {}; }
  om::Attributes::StatusInfo status(om::HalfedgeHandle) const override { return {}; }
  // Half-edge connectivity: only OpenMesh's own .om format asks for it.
  int get_halfedge_id(om::VertexHandle) override { return -1; }
  int get_halfedge_id(om::FaceHandle) override { return -1; }
  int get_next_halfedge_id(om::HalfedgeHandle) override { return -1; }
  int get_to_vertex_id(om::HalfedgeHandle) override { return -1; }
  int get_face_id(om::HalfedgeHandle) override { return -1; }

 private:
  static bool inRange(int idx, size_t size) { return idx >= 0 && static_cast<size_t>(idx) < size; }
  static om::Vec3f vec(const std::vector<glm::vec3>& a, om::VertexHandle vh) {
    if (!inRange(vh.idx(), a.size())) return om::Vec3f(0.0f, 0.0f, 0.0f);
    const glm::vec3& v = a[vh.idx()];
    return om::Vec3f(v.x, v.y, v.z);
  }

  const TriMesh& mesh_;
  std::vector<glm::vec3> faceNormals_;
  size_t edgeCount_ = 0;
  om::BaseKernel noProperties_;  // the PLY writer lists the kernel's custom properties
};

// OpenMesh 9's OFF reader only parses the header ([ST][C][N]OFF) when it reads a named file
// through IOManager; from a stream it reuses whatever the previous file set. So OFF goes
// through a private temporary file.
class TemporaryFile {
 public:
  explicit TemporaryFile(const char* suffix) {
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
    std::string pattern = (ec ? std::string("/tmp") : dir.string()) + "/mimic-mesh-XXXXXX" + suffix;
    const int fd = ::mkstemps(pattern.data(), static_cast<int>(std::strlen(suffix)));
    if (fd >= 0) {
      ::close(fd);
      path_ = pattern;
    }
  }
  ~TemporaryFile() {
    if (!path_.empty()) std::remove(path_.c_str());
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

bool runReader(const PreparedMesh& prepared, MeshFormat format, CollectingImporter* importer,
               std::string* error) {
  omio::Options opt = omio::Options::VertexNormal | omio::Options::VertexTexCoord;
  std::istringstream in(prepared.bytes);
  switch (format) {
    case MeshFormat::Obj:
      return omio::OBJReader().read(in, *importer, opt);
    case MeshFormat::Ply:
      return omio::PLYReader().read(in, *importer, opt);
    case MeshFormat::Stl:
      if (prepared.binary) opt += omio::Options::Binary;
      return omio::STLReader().read(in, *importer, opt);
    case MeshFormat::Off: {
      TemporaryFile tmp(".off");
      if (tmp.path().empty()) {
        *error = "cannot create a temporary file for OpenMesh's OFF reader";
        return false;
      }
      std::ofstream out(tmp.path(), std::ios::binary);
      out << prepared.bytes;
      out.close();
      if (!out) {
        *error = "cannot write the temporary file " + tmp.path();
        return false;
      }
      return omio::IOManager().read(tmp.path(), *importer, opt);
    }
    case MeshFormat::Gltf:
    case MeshFormat::Glb:
      break;
  }
  *error = "internal error: not an OpenMesh format";
  return false;
}

TriMesh toTriMesh(CollectingImporter& im) {
  TriMesh mesh;
  mesh.positions = std::move(im.positions);
  for (const std::vector<uint32_t>& poly : im.polygons)
    for (size_t k = 1; k + 1 < poly.size(); ++k)
      mesh.triangles.push_back({poly[0], poly[k], poly[k + 1]});
  const bool anyNormal =
      std::find(im.hasNormal.begin(), im.hasNormal.end(), 1) != im.hasNormal.end();
  if (anyNormal) {
    const std::vector<glm::vec3> computed = robustVertexNormals(mesh.positions, mesh.triangles);
    mesh.normals = std::move(im.normals);
    for (size_t i = 0; i < mesh.normals.size(); ++i)
      if (!im.hasNormal[i]) mesh.normals[i] = computed[i];
  }
  if (std::find(im.hasUv.begin(), im.hasUv.end(), 1) != im.hasUv.end())
    mesh.uvs = std::move(im.uvs);
  return mesh;
}

std::string describe(const glm::vec3& p) {
  std::ostringstream s;
  s.precision(kFloatDigits);
  s << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

// Compares OpenMesh's result with Mimic's own reading of the file; empty when they agree.
std::string findMisread(const PreparedMesh& prepared, MeshFormat format,
                        const CollectingImporter& im) {
  if (format == MeshFormat::Stl) {
    // Corners merged by position: compare each facet's corner positions, with OpenMesh's
    // merge tolerance.
    if (prepared.positions.size() != 3 * im.polygons.size()) return "facet count differs";
    for (size_t f = 0; f < im.polygons.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const glm::vec3& got = im.positions[im.polygons[f][k]];
        const glm::vec3& want = prepared.positions[3 * f + k];
        if (glm::any(glm::greaterThan(glm::abs(got - want), glm::vec3(FLT_MIN))))
          return "facet " + std::to_string(f) + " corner " + std::to_string(k) + " is " +
                 describe(got) + " instead of " + describe(want);
      }
    return "";
  }
  if (prepared.positions.size() != im.positions.size()) return "vertex count differs";
  for (size_t i = 0; i < im.positions.size(); ++i)
    if (std::memcmp(&im.positions[i], &prepared.positions[i], sizeof(glm::vec3)) != 0)
      return "vertex " + std::to_string(i) + " is " + describe(im.positions[i]) + " instead of " +
             describe(prepared.positions[i]);
  uint64_t hash = PreparedMesh::kPolygonHashSeed;
  for (const std::vector<uint32_t>& poly : im.polygons)
    hashPolygon(&hash, poly.data(), poly.size());
  if (hash != prepared.polygonHash) return "its faces differ from the file's";
  return "";
}

}  // namespace

Expected<TriMesh> readWithOpenMesh(const PreparedMesh& prepared, MeshFormat format) {
  CollectingImporter importer;
  std::string error;
  OpenMeshSession session;
  bool ok = false;
  try {
    ok = runReader(prepared, format, &importer, &error);
  } catch (const std::exception& e) {
    return Error{std::string("OpenMesh failed: ") + e.what()};
  }
  if (!error.empty()) return Error{error};
  if (!ok) return Error{"OpenMesh could not read the data"};
  if (!importer.error.empty()) return Error{importer.error};
  if (prepared.vertexCountKnown && importer.n_vertices() != prepared.vertexCount)
    return Error{"OpenMesh read " + std::to_string(importer.n_vertices()) +
                 " vertices where the file declares " + std::to_string(prepared.vertexCount)};
  if (importer.n_faces() != prepared.faceCount)
    return Error{"OpenMesh read " + std::to_string(importer.n_faces()) + " of the " +
                 std::to_string(prepared.faceCount) + " faces in the file"};
  if (std::string misread = findMisread(prepared, format, importer); !misread.empty())
    return Error{"OpenMesh misread the file: " + misread};
  return toTriMesh(importer);
}

Expected<std::string> writeWithOpenMesh(const TriMesh& mesh, MeshFormat format, bool binary) {
  TriMeshExporter exporter(mesh);
  omio::Options opt;
  if (format != MeshFormat::Stl) {
    opt += omio::Options::VertexNormal;
    if (!mesh.uvs.empty()) opt += omio::Options::VertexTexCoord;
  }
  if (binary && (format == MeshFormat::Ply || format == MeshFormat::Stl))
    opt += omio::Options::Binary;
  std::ostringstream out;
  OpenMeshSession session;
  bool ok = false;
  try {
    switch (format) {
      case MeshFormat::Obj:
        ok = omio::OBJWriter().write(out, exporter, opt, kFloatDigits);
        break;
      case MeshFormat::Off:
        ok = omio::OFFWriter().write(out, exporter, opt, kFloatDigits);
        break;
      case MeshFormat::Ply:
        ok = omio::PLYWriter().write(out, exporter, opt, kFloatDigits);
        break;
      case MeshFormat::Stl:
        ok = omio::STLWriter().write(out, exporter, opt, kFloatDigits);
        break;
      case MeshFormat::Gltf:
      case MeshFormat::Glb:
        return Error{"internal error: not an OpenMesh format"};
    }
  } catch (const std::exception& e) {
    return Error{std::string("OpenMesh failed: ") + e.what()};
  }
  if (!ok || !out) return Error{"OpenMesh could not write the mesh"};
  return out.str();
}

}  // namespace mimic::detail
