// glTF 2.0 morph-target animation through tinygltf (see gltf_animation.h for the layout).
#include "mimic/io/gltf_animation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <sstream>

#include <glm/geometric.hpp>

#include <tiny_gltf.h>

#include "gltf_parts.h"
#include "mimic/util/atomic_file.h"

namespace mimic {
namespace {

namespace tg = tinygltf;

constexpr double kMillimetresPerMetre = 1000.0;
constexpr double kMaxFps = 1000.0;
// tinygltf writes accessor and sparse byte offsets as int.
constexpr size_t kMaxBufferBytes = size_t(std::numeric_limits<int32_t>::max());

tg::Value toValue(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::boolean:
      return tg::Value(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
      if (j.get<double>() >= double(std::numeric_limits<int>::min()) &&
          j.get<double>() <= double(std::numeric_limits<int>::max()))
        return tg::Value(j.get<int>());
      return tg::Value(j.get<double>());
    case nlohmann::json::value_t::number_float:
      return tg::Value(j.get<double>());
    case nlohmann::json::value_t::string:
      return tg::Value(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      tg::Value::Array a;
      for (const auto& e : j) a.push_back(toValue(e));
      return tg::Value(std::move(a));
    }
    case nlohmann::json::value_t::object: {
      tg::Value::Object o;
      for (const auto& [k, v] : j.items()) o[k] = toValue(v);
      return tg::Value(std::move(o));
    }
    default:
      return tg::Value();
  }
}

// One region of the buffer: its bytes, later placed at a 4-byte aligned offset.
struct Region {
  std::vector<unsigned char> bytes;
  template <class T>
  size_t append(const std::vector<T>& values) {
    const size_t offset = bytes.size();
    const size_t n = values.size() * sizeof(T);
    bytes.resize(offset + n);
    if (n) std::memcpy(bytes.data() + offset, values.data(), n);
    while (bytes.size() % 4) bytes.push_back(0);  // keeps every float array aligned
    return offset;
  }
};

struct ModelBuilder {
  tg::Model model;
  std::vector<unsigned char>& data() { return model.buffers[0].data; }

  // Places a region in the buffer as one bufferView; -1 when it is empty.
  int addView(const Region& r, int target, size_t byteStride = 0) {
    if (r.bytes.empty()) return -1;
    std::vector<unsigned char>& d = data();
    tg::BufferView v;
    v.buffer = 0;
    v.byteOffset = d.size();
    v.byteLength = r.bytes.size();
    v.byteStride = byteStride;
    v.target = target;
    d.insert(d.end(), r.bytes.begin(), r.bytes.end());
    model.bufferViews.push_back(v);
    return int(model.bufferViews.size() - 1);
  }

  int addAccessor(int view, size_t byteOffset, int componentType, size_t count, int type) {
    tg::Accessor a;
    a.bufferView = view;
    a.byteOffset = byteOffset;
    a.componentType = componentType;
    a.count = count;
    a.type = type;
    model.accessors.push_back(a);
    return int(model.accessors.size() - 1);
  }
};

template <class V>
void setMinMax(tg::Accessor* a, const V& lo, const V& hi) {
  a->minValues.clear();
  a->maxValues.clear();
  for (int c = 0; c < V::length(); ++c) {
    a->minValues.push_back(lo[c]);
    a->maxValues.push_back(hi[c]);
  }
}

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::string lowerExtension(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

}  // namespace

const char* toString(MorphInterpolation interpolation) {
  return interpolation == MorphInterpolation::Step ? "STEP" : "LINEAR";
}

Status GltfAnimationOptions::validate() const {
  if (!(std::isfinite(fps) && fps > 0.0 && fps <= kMaxFps))
    return Error{"fps must be in (0, 1000], not " + std::to_string(fps)};
  if (!(std::isfinite(positionTolerance) && positionTolerance >= 0.0))
    return Error{"positionTolerance must be a finite number >= 0 (mm)"};
  if (!(std::isfinite(normalTolerance) && normalTolerance >= 0.0))
    return Error{"normalTolerance must be a finite number >= 0"};
  if (name.empty()) return Error{"name must not be empty"};
  if (!metadata.is_object()) return Error{"metadata must be a JSON object"};
  return {};
}

GltfAnimationWriter::GltfAnimationWriter(GltfAnimationOptions options, TriMesh rest)
    : options_(std::move(options)), rest_(std::move(rest)) {
  restMetres_.resize(rest_.positions.size());
  for (size_t i = 0; i < restMetres_.size(); ++i)
    restMetres_[i] = glm::vec3(glm::dvec3(rest_.positions[i]) / kMillimetresPerMetre);
  summary_.vertices = rest_.vertexCount();
  summary_.triangles = rest_.triangleCount();
}

Expected<GltfAnimationWriter> GltfAnimationWriter::create(const TriMesh& rest,
                                                          const GltfAnimationOptions& options) {
  if (Status st = options.validate(); !st) return withContext(st.error(), "glTF animation");
  MeshCheckOptions check;
  check.requireManifold = false;
  if (Status st = checkMesh(rest, check); !st)
    return withContext(st.error(), "glTF animation: rest mesh");
  if (Status st = validateMeshParts(options.parts, rest.triangleCount()); !st)
    return withContext(st.error(), "glTF animation: parts");
  TriMesh base = rest;
  // The base NORMAL must be unit length (the validator checks); recompute where it is not.
  const std::vector<glm::vec3> computed = computeVertexNormals(base.positions, base.triangles);
  if (base.normals.empty()) base.normals = computed;
  for (size_t i = 0; i < base.normals.size(); ++i) {
    const float len = glm::length(base.normals[i]);
    base.normals[i] = finite(base.normals[i]) && len > 1e-6f ? base.normals[i] / len : computed[i];
  }
  return GltfAnimationWriter(options, std::move(base));
}

GltfAnimationWriter::Offsets GltfAnimationWriter::encodeOffsets(std::span<const glm::vec3> values,
                                                                const std::vector<glm::vec3>& rest,
                                                                const std::vector<glm::vec3>& base,
                                                                double scale, double tolerance,
                                                                double* maxOmitted) const {
  const size_t n = base.size();
  Offsets out;
  std::vector<glm::vec3> all(n);
  for (size_t i = 0; i < n; ++i) {
    // In double, from the float base as written, so that base + offset lands on the value.
    const glm::vec3 d(glm::dvec3(values[i]) / scale - glm::dvec3(base[i]));
    all[i] = d;
    // Moved or not is judged against the caller's rest values: the base in the file is
    // rounded (mm to m), and that rounding must not make a vertex that stayed count as moved.
    const glm::dvec3 moved = glm::dvec3(values[i]) - glm::dvec3(rest[i]);
    const double m = std::max({std::fabs(moved.x), std::fabs(moved.y), std::fabs(moved.z)});
    const bool omit = tolerance > 0.0 ? m <= tolerance : m == 0.0;
    if (omit) {
      *maxOmitted = std::max(*maxOmitted, m);
      continue;
    }
    out.indices.push_back(uint32_t(i));
    out.values.push_back(d);
  }
  const size_t indexBytes = n <= 65535 ? 2 : 4;
  if (out.indices.size() * (indexBytes + 12) >= n * 12) {
    out.dense = true;
    out.indices.clear();
    out.values = std::move(all);
  }
  if (!out.values.empty()) {
    out.min = out.max = out.values[0];
    for (const glm::vec3& v : out.values) {
      out.min = glm::min(out.min, v);
      out.max = glm::max(out.max, v);
    }
    if (!out.dense && out.values.size() < n) {  // the implicit zeros count too
      out.min = glm::min(out.min, glm::vec3(0.0f));
      out.max = glm::max(out.max, glm::vec3(0.0f));
    }
  }
  return out;
}

Status GltfAnimationWriter::addFrame(int frame, std::span<const glm::vec3> positions,
                                     std::span<const glm::vec3> normals) {
  const std::string where = "glTF animation: frame " + std::to_string(frame);
  const size_t n = rest_.vertexCount();
  if (positions.size() != n || normals.size() != n)
    return Error{where + " has " + std::to_string(positions.size()) + " positions and " +
                 std::to_string(normals.size()) + " normals; the rest mesh has " +
                 std::to_string(n) + " vertices"};
  if (!frames_.empty() && frame <= frames_.back().frame)
    return Error{where + " comes after frame " + std::to_string(frames_.back().frame) +
                 ": frames must be added in increasing order"};
  if (frames_.size() >= kMaxGltfAnimationFrames)
    return Error{where + ": at most " + std::to_string(kMaxGltfAnimationFrames) +
                 " frames per file (the weights animation grows with frames^2): split the range"};
  for (size_t i = 0; i < n; ++i)
    if (!finite(positions[i]) || !finite(normals[i]))
      return Error{where + ": vertex " + std::to_string(i) +
                   " has a non-finite position or normal"};
  // A frame whose time would not be after the previous one's in float is not a valid sampler.
  if (!frames_.empty()) {
    const int origin = std::min(0, frames_.front().frame);
    if (!(float((frame - origin) / options_.fps) >
          float((frames_.back().frame - origin) / options_.fps)))
      return Error{where + " has the same time as frame " + std::to_string(frames_.back().frame) +
                   " in float seconds (frames too large for their fps)"};
  }

  Frame f;
  f.frame = frame;
  f.positions = encodeOffsets(positions, rest_.positions, restMetres_, kMillimetresPerMetre,
                              options_.positionTolerance, &summary_.maxOmittedPositionOffset);
  f.normals = encodeOffsets(normals, rest_.normals, rest_.normals, 1.0, options_.normalTolerance,
                            &summary_.maxOmittedNormalOffset);
  summary_.storedPositionOffsets += f.positions.dense ? n : f.positions.indices.size();
  summary_.storedNormalOffsets += f.normals.dense ? n : f.normals.indices.size();
  summary_.denseAccessors += size_t(f.positions.dense) + size_t(f.normals.dense);
  ++summary_.frames;
  frames_.push_back(std::move(f));
  frameNumbers_.push_back(frame);
  return {};
}

Expected<std::string> GltfAnimationWriter::encode(bool binary) const {
  if (frames_.empty()) return Error{"glTF animation: no frame to write"};
  const size_t n = rest_.vertexCount();
  const size_t k = frames_.size();

  // Estimate first: a bake too large for tinygltf's int offsets fails cleanly.
  size_t estimate = n * 32 + rest_.triangleCount() * 12 + k * (k + 1) * 4;
  for (const Frame& f : frames_)
    estimate += (f.positions.values.size() + f.normals.values.size()) * 16;
  if (estimate > kMaxBufferBytes)
    return Error{"glTF animation: about " + std::to_string(estimate >> 20) +
                 " MiB of data, more than the 2 GiB a file can hold: bake fewer frames per file"};

  ModelBuilder b;
  tg::Model& model = b.model;
  model.asset.version = "2.0";
  model.asset.generator = "Mimic";
  model.buffers.emplace_back();

  // Base mesh.
  tg::Primitive prim;  // every part's primitive: the same vertices and morph targets
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  int triangleView = -1;
  {
    Region pos, nrm, uv, idx;
    pos.append(restMetres_);
    nrm.append(rest_.normals);
    idx.append(rest_.triangles);
    const int posView = b.addView(pos, TINYGLTF_TARGET_ARRAY_BUFFER);
    const int nrmView = b.addView(nrm, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["POSITION"] =
        b.addAccessor(posView, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
    const Aabb box = boundingBox(restMetres_);
    setMinMax(&model.accessors.back(), box.min, box.max);
    prim.attributes["NORMAL"] =
        b.addAccessor(nrmView, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
    if (!rest_.uvs.empty()) {
      uv.append(rest_.uvs);
      prim.attributes["TEXCOORD_0"] =
          b.addAccessor(b.addView(uv, TINYGLTF_TARGET_ARRAY_BUFFER), 0,
                        TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC2);
    }
    triangleView = b.addView(idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }

  // Morph targets: dense values, sparse indices and sparse values each in one bufferView.
  const bool shortIndices = n <= 65535;
  Region dense, sparseIndices, sparseValues;
  struct Placed {
    size_t offset = 0, indexOffset = 0;
  };
  std::vector<std::array<Placed, 2>> placed(k);
  for (size_t t = 0; t < k; ++t) {
    const Offsets* attrs[2] = {&frames_[t].positions, &frames_[t].normals};
    for (int a = 0; a < 2; ++a) {
      const Offsets& o = *attrs[a];
      if (o.values.empty()) continue;
      if (o.dense) {
        placed[t][a].offset = dense.append(o.values);
        continue;
      }
      placed[t][a].offset = sparseValues.append(o.values);
      if (shortIndices) {
        std::vector<uint16_t> idx(o.indices.begin(), o.indices.end());
        placed[t][a].indexOffset = sparseIndices.append(idx);
      } else {
        placed[t][a].indexOffset = sparseIndices.append(o.indices);
      }
    }
  }
  // Several vertex accessors share the dense view, so it needs a byteStride.
  const int denseView = b.addView(dense, TINYGLTF_TARGET_ARRAY_BUFFER, 12);
  const int indexView = b.addView(sparseIndices, 0);
  const int valueView = b.addView(sparseValues, 0);
  for (size_t t = 0; t < k; ++t) {
    const Offsets* attrs[2] = {&frames_[t].positions, &frames_[t].normals};
    std::map<std::string, int> target;
    for (int a = 0; a < 2; ++a) {
      const Offsets& o = *attrs[a];
      int acc;
      if (o.values.empty()) {
        acc = b.addAccessor(-1, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
      } else if (o.dense) {
        acc = b.addAccessor(denseView, placed[t][a].offset, TINYGLTF_COMPONENT_TYPE_FLOAT, n,
                            TINYGLTF_TYPE_VEC3);
      } else {
        acc = b.addAccessor(-1, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, n, TINYGLTF_TYPE_VEC3);
        tg::Accessor& s = model.accessors.back();
        s.sparse.isSparse = true;
        s.sparse.count = int(o.indices.size());
        s.sparse.indices.bufferView = indexView;
        s.sparse.indices.byteOffset = int(placed[t][a].indexOffset);
        s.sparse.indices.componentType = shortIndices ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                                      : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        s.sparse.values.bufferView = valueView;
        s.sparse.values.byteOffset = int(placed[t][a].offset);
      }
      setMinMax(&model.accessors[size_t(acc)], o.min, o.max);
      target[a == 0 ? "POSITION" : "NORMAL"] = acc;
    }
    prim.targets.push_back(std::move(target));
  }

  tg::Mesh mesh;
  mesh.name = options_.name;
  detail::addPartPrimitives(&model, prim, triangleView, rest_.triangleCount(), options_.parts,
                            &mesh);
  mesh.weights.assign(k, 0.0);
  mesh.weights[0] = 1.0;
  tg::Value::Array names;
  for (int f : frameNumbers_) names.push_back(tg::Value("frame_" + std::to_string(f)));
  tg::Value::Object meshExtras;
  meshExtras["targetNames"] = tg::Value(std::move(names));
  mesh.extras = tg::Value(std::move(meshExtras));
  model.meshes.push_back(std::move(mesh));

  tg::Node node;
  node.name = options_.name;
  node.mesh = 0;
  model.nodes.push_back(node);
  tg::Scene scene;
  scene.name = options_.name;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  // The weights animation: target t is fully on at frame t's time.
  const int origin = std::min(0, frameNumbers_.front());
  std::vector<float> times(k);
  for (size_t t = 0; t < k; ++t) times[t] = float((frameNumbers_[t] - origin) / options_.fps);
  std::vector<float> weights(k * k, 0.0f);
  for (size_t t = 0; t < k; ++t) weights[t * k + t] = 1.0f;
  Region in, out;
  in.append(times);
  out.append(weights);
  tg::AnimationSampler sampler;
  sampler.input =
      b.addAccessor(b.addView(in, 0), 0, TINYGLTF_COMPONENT_TYPE_FLOAT, k, TINYGLTF_TYPE_SCALAR);
  model.accessors.back().minValues = {times.front()};
  model.accessors.back().maxValues = {times.back()};
  sampler.output = b.addAccessor(b.addView(out, 0), 0, TINYGLTF_COMPONENT_TYPE_FLOAT, k * k,
                                 TINYGLTF_TYPE_SCALAR);
  sampler.interpolation = toString(options_.interpolation);
  tg::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";
  tg::Animation anim;
  anim.name = options_.name;
  anim.samplers.push_back(sampler);
  anim.channels.push_back(channel);
  model.animations.push_back(anim);

  nlohmann::json meta = options_.metadata;
  meta["fps"] = options_.fps;
  meta["frame_first"] = frameNumbers_.front();
  meta["frame_last"] = frameNumbers_.back();
  meta["frames"] = frameNumbers_;
  meta["time_origin_frame"] = origin;
  meta["interpolation"] = toString(options_.interpolation);
  meta["position_tolerance_mm"] = options_.positionTolerance;
  meta["normal_tolerance"] = options_.normalTolerance;
  meta["units"] = "m";
  tg::Value::Object assetExtras;
  assetExtras["mimic"] = toValue(meta);
  model.asset.extras = tg::Value(std::move(assetExtras));

  tg::TinyGLTF writer;
  std::ostringstream stream;
  try {
    if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/false, binary) || !stream)
      return Error{"glTF animation: tinygltf could not encode the model"};
  } catch (const std::exception& e) {
    return Error{std::string("glTF animation: tinygltf could not encode the model: ") + e.what()};
  }
  return stream.str();
}

Expected<GltfAnimationSummary> GltfAnimationWriter::write(const std::filesystem::path& path) const {
  const std::string ext = lowerExtension(path);
  if (ext != ".glb" && ext != ".gltf")
    return Error{path.string() + ": the extension must be .glb or .gltf"};
  Expected<std::string> bytes = encode(ext == ".glb");
  if (!bytes) return withContext(bytes.error(), path.string());
  if (Status st = writeFileAtomically(path, *bytes); !st) return st.error();
  GltfAnimationSummary s = summary_;
  s.bytes = bytes->size();
  return s;
}

}  // namespace mimic
