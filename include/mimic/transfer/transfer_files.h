#pragma once
// The files of a transferred face, as `mimic transfer` and the viewer's transfer panel write
// them beside a scene file S.mimic:
//   S.mimic            the scene; face: {mask, mesh, landmarks}, paths relative to it
//   S.mask.json        the transferred mask (its control grid lies on the new face)
//   S.transfer.json    where the relaxation stopped (serializeTransferState plus the reference
//                      mask's path), to rerun from
//   S.face.ply         the face in millimetres, when its source file is not (or has no file)
//   S.landmarks.json   the landmarks, when they have no file of their own (placed in the viewer)
// Every file is written atomically, the scene last, so an interrupted save leaves the previous
// scene pointing at complete files.
//
// Units: a mesh's length unit is "mm", "cm", "m" or a positive number of millimetres per unit
// (the landmark files' convention, landmarks.h). Errors name the file or the parameter.

#include <filesystem>
#include <string>

#include "mimic/anim/scene.h"
#include "mimic/geometry/mesh.h"
#include "mimic/mask/wrinkle_mask.h"
#include "mimic/transfer/landmarks.h"
#include "mimic/transfer/mask_transfer.h"
#include "mimic/util/expected.h"

namespace mimic {

// "mm" -> 1, "cm" -> 10, "m" -> 1000, "2.5" -> 2.5; `what` names the parameter in the error.
Expected<double> parseLengthUnits(const std::string& text, const std::string& what);

// Files beside a scene: ("shot.mimic", ".mask.json") -> "shot.mask.json".
std::filesystem::path besideScene(const std::filesystem::path& scene, const std::string& suffix);

// Reads a face mesh for a transfer (non-manifold edges allowed: scans have a few) and scales
// it to millimetres (normals dropped when scaled).
Expected<TriMesh> readTransferFace(const std::filesystem::path& path, double mmPerUnit);

// A TransferState with the reference mask it came from (empty: the built-in reference mask).
struct StoredTransferState {
  TransferState state;
  std::filesystem::path referenceMask;  // as the process opens it
};

// Writes the state JSON with "reference_mask" relative to the file's directory (when set).
Status saveTransferState(const std::filesystem::path& path, const StoredTransferState& stored);
Expected<StoredTransferState> loadTransferState(const std::filesystem::path& path);

// What a transfer leaves to save.
struct TransferSceneFiles {
  const TriMesh* face = nullptr;   // mm; required
  std::filesystem::path faceFile;  // a mm mesh file the scene may name; empty: write S.face.ply
  const Landmarks* landmarks = nullptr;  // required
  std::filesystem::path landmarksFile;   // the landmarks' own file; empty: write S.landmarks.json
  const WrinkleMask* mask = nullptr;     // the transferred mask; required
  const StoredTransferState* state = nullptr;  // required
};

// Writes the files above for `scenePath` and then the scene itself, with `scene`'s face set to
// them; returns that face (paths as the process opens them).
Expected<SceneFace> writeTransferScene(const std::filesystem::path& scenePath, Scene scene,
                                       const TransferSceneFiles& files);

}  // namespace mimic
