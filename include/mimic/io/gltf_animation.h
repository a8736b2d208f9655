#pragma once
// An animated mesh as glTF 2.0 (.glb or .gltf with an embedded buffer): the rest mesh as the
// base, one morph target per baked frame and a weights animation that plays them at their
// times. This is what `mimic bake` writes (docs/bake.md).
//
// Layout.
//   - One node, one mesh, one triangle primitive per part (`parts`, below; one without parts):
//     the rest mesh's POSITION, NORMAL, TEXCOORD_0 (when the mesh has uvs), dense and shared by
//     every primitive, and each part's run of the indices.
//   - Morph target k (baked frame f_k): POSITION = frame positions - rest positions, NORMAL =
//     frame normals - rest normals. A target stores only the vertices whose offset exceeds the
//     tolerance below, as a sparse accessor over implicit zeros; where most vertices move, a
//     dense accessor is smaller and is written instead; a frame that equals the rest mesh has
//     an accessor of zeros with no data at all.
//   - The mesh's targetNames (mesh.extras.targetNames, read by Blender and three.js) are
//     "frame_<f_k>"; its default weights show the first baked frame, so a viewer that does
//     not play animations shows the face at that frame rather than at rest.
//   - One animation, one sampler: input = the frames' times, output = weights; at time t_k the
//     weights are 1 for target k and 0 elsewhere. LINEAR (the default) blends the positions of
//     consecutive baked frames between their times, which is exactly linear interpolation of
//     the vertex positions: it reproduces every baked frame at its time and plays smoothly at
//     any display rate, and at most two targets are active at once (three.js blends 8 at
//     most). STEP holds each frame until the next.
//   - asset.extras.mimic: fps, the first and last baked frame, the baked frames, the time origin,
//     the interpolation and the tolerances, plus the caller's own metadata.
//
// Units: Mimic's millimetres in, glTF's metres in the file (divided by 1000, as writeMesh does);
// axes need no change (+Y up, the face looks toward +Z in both). Time: frame f is at
// (f - timeOriginFrame) / fps seconds, where timeOriginFrame is 0 unless a baked frame is
// negative (glTF times start at 0), in which case it is the first baked frame.
//
// Fidelity: for a vertex that a target stores, rest + offset equals the frame's position to
// float precision (the offset is computed in double from the float values in the file); for a
// vertex it leaves out, the frame's position differs from the rest by at most the tolerance in
// every coordinate. With tolerances of 0 only exact zero offsets are left out.
//
// Contract: create() checks the options and the rest mesh (checkMesh, non-manifold allowed);
// addFrame() takes frames in strictly increasing order, with one finite position and normal
// per rest vertex, and stores them already encoded (sparse), so memory is what the file will
// weigh, not all frames' full arrays. Errors name the frame and the problem. write() is
// atomic. At most kMaxGltfAnimationFrames frames: the weights animation holds frames^2 floats.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "mimic/geometry/mesh.h"
#include "mimic/io/mesh_io.h"
#include "mimic/util/expected.h"

namespace mimic {

inline constexpr size_t kMaxGltfAnimationFrames = 1000;

enum class MorphInterpolation { Linear, Step };

// "LINEAR" / "STEP", as glTF spells them.
const char* toString(MorphInterpolation interpolation);

struct GltfAnimationOptions {
  double fps = 24.0;  // > 0, <= 1000
  MorphInterpolation interpolation = MorphInterpolation::Linear;
  // A vertex whose offset from the rest mesh is at most this in every coordinate is left out
  // of a frame's target. 10 micrometres is a thirtieth of a pixel of a 720p close-up of the
  // face; on the demo shot it halves the stored positions against 1 um (docs/bake.md).
  double positionTolerance = 0.01;  // mm, >= 0
  double normalTolerance = 1e-3;    // unit-normal components (0.06 degrees), >= 0
  std::string name = "mimic_face";  // node, mesh and animation name
  // Written under asset.extras.mimic next to the animation's own fields; must be an object.
  nlohmann::json metadata = nlohmann::json::object();
  // The rest mesh's triangles split by material, as MeshWriteOptions::parts (mesh_io.h): one
  // primitive per non-empty part, all on the same vertices and the same morph targets. Empty:
  // one primitive without a material.
  std::vector<MeshPart> parts;
  Status validate() const;
};

struct GltfAnimationSummary {
  size_t vertices = 0;
  size_t triangles = 0;
  size_t frames = 0;
  size_t storedPositionOffsets = 0;       // vertices stored over all targets' POSITION
  size_t storedNormalOffsets = 0;         // vertices stored over all targets' NORMAL
  size_t denseAccessors = 0;              // targets' accessors written dense rather than sparse
  double maxOmittedPositionOffset = 0.0;  // mm, largest coordinate of an offset left out
  double maxOmittedNormalOffset = 0.0;
  size_t bytes = 0;  // of the encoded file; 0 until encoded
};

class GltfAnimationWriter {
 public:
  static Expected<GltfAnimationWriter> create(const TriMesh& rest,
                                              const GltfAnimationOptions& options = {});

  // Frame `frame`'s positions (mm) and unit normals, in the rest mesh's vertex order.
  Status addFrame(int frame, std::span<const glm::vec3> positions,
                  std::span<const glm::vec3> normals);

  size_t frameCount() const { return frames_.size(); }
  const std::vector<int>& frames() const { return frameNumbers_; }

  // The file's bytes: GLB when `binary`, else glTF JSON with the buffer as a data URI.
  // Error when no frame was added.
  Expected<std::string> encode(bool binary) const;
  // Encodes by the path's extension (.glb or .gltf, case-insensitive) and writes atomically.
  // Errors name the path.
  Expected<GltfAnimationSummary> write(const std::filesystem::path& path) const;

  // Counts so far (bytes stays 0: see write()).
  const GltfAnimationSummary& summary() const { return summary_; }

 private:
  // One target attribute: sparse (indices ascending, values) or dense (values only, one per
  // vertex), in metres (positions) or unit-vector components (normals).
  struct Offsets {
    bool dense = false;
    std::vector<uint32_t> indices;
    std::vector<glm::vec3> values;
    glm::vec3 min{0.0f}, max{0.0f};  // over every vertex, the implicit zeros included
  };
  struct Frame {
    int frame = 0;
    Offsets positions, normals;
  };

  GltfAnimationWriter(GltfAnimationOptions options, TriMesh rest);
  // Offsets of `values` from `base` (file units: values / scale); a vertex is left out when
  // it is within `tolerance` of `rest` (caller units) in every coordinate.
  Offsets encodeOffsets(std::span<const glm::vec3> values, const std::vector<glm::vec3>& rest,
                        const std::vector<glm::vec3>& base, double scale, double tolerance,
                        double* maxOmitted) const;

  GltfAnimationOptions options_;
  TriMesh rest_;                       // mm, with unit normals
  std::vector<glm::vec3> restMetres_;  // the base POSITION as written
  std::vector<Frame> frames_;
  std::vector<int> frameNumbers_;
  GltfAnimationSummary summary_;
};

}  // namespace mimic
