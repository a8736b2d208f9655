// mimic bake SCENE --out FILE.glb|.gltf [--frames SPEC]: the scene's animated face as glTF 2.0,
// one morph target per frame with a weights animation (include/mimic/io/gltf_animation.h,
// docs/bake.md). Everything the user gave is checked before any frame is computed: a bad
// scene, frame spec or output name exits 2 with the problems (the scene loader's, one line
// each); a failure while computing or writing exits 1 and leaves any existing file untouched.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "face_source.h"
#include "mimic/anim/frame_evaluator.h"
#include "mimic/anim/frame_spec.h"
#include "mimic/io/gltf_animation.h"
#include "mimic/mask/mouth_cavity.h"

namespace mimic::app {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;
constexpr const char* kCmd = "bake";

struct BakeOpts {
  std::string scene;
  std::string out;
  std::string frames;  // empty: the scene's range
  std::string interpolation = "linear";
  double tolerance = GltfAnimationOptions{}.positionTolerance;
  double normalTolerance = GltfAnimationOptions{}.normalTolerance;
  int density = TessellationOptions{}.samplesPerPatch;
  int refinement = TessellationOptions{}.wrinkleRefinement;
  bool noBulges = false;
  bool json = false;
};

// Each line of a multi-line error (the scene loader reports every problem) as its own line.
int failAll(const std::string& message, int code) {
  std::istringstream lines(message);
  std::string line;
  while (std::getline(lines, line)) fail(kCmd, line, code);
  return code;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// The frames to bake, ascending (a glTF animation's times must increase), or a usage error.
Expected<std::vector<int>> bakeFrames(const BakeOpts& o, const Scene& scene) {
  const std::string spec =
      o.frames.empty() ? std::to_string(scene.frameStart) + "-" + std::to_string(scene.frameEnd)
                       : o.frames;
  Expected<std::vector<int>> frames = parseFrameSpec(spec);
  if (!frames) return frames.error();
  std::sort(frames->begin(), frames->end());
  if (frames->front() < scene.frameStart)
    return Error{"frame " + std::to_string(frames->front()) +
                 " is before the scene's first frame " + std::to_string(scene.frameStart) + " (" +
                 o.scene + "), where the simulation starts"};
  if (frames->size() > kMaxGltfAnimationFrames)
    return Error{"--frames " + spec + " has " + std::to_string(frames->size()) +
                 " frames; one glTF file holds at most " + std::to_string(kMaxGltfAnimationFrames) +
                 " (its weights animation grows with frames^2): bake the range in parts"};
  return frames;
}

// One updating line on a terminal; nothing otherwise (the summary follows either way).
void progress(bool tty, size_t done, size_t total, int frame) {
  if (!tty) return;
  std::fprintf(stderr, "\rbaking frame %d  %zu/%zu (%3.0f%%)", frame, done, total,
               100.0 * double(done) / double(total));
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

Json summaryJson(const BakeOpts& o, const GltfAnimationSummary& s, const std::vector<int>& frames,
                 const Scene& scene, const std::vector<int>& unstable, double seconds) {
  const double perTarget = double(s.vertices) * double(s.frames);
  return {
      {"file", o.out},
      {"scene", o.scene},
      {"frames", s.frames},
      {"first", frames.front()},
      {"last", frames.back()},
      {"fps", scene.fps},
      {"vertices", s.vertices},
      {"triangles", s.triangles},
      {"bytes", s.bytes},
      {"interpolation", lower(toString(o.interpolation == "step" ? MorphInterpolation::Step
                                                                 : MorphInterpolation::Linear))},
      {"stored_position_fraction", double(s.storedPositionOffsets) / perTarget},
      {"stored_normal_fraction", double(s.storedNormalOffsets) / perTarget},
      {"dense_accessors", s.denseAccessors},
      {"max_omitted_position_offset_mm", s.maxOmittedPositionOffset},
      {"max_omitted_normal_offset", s.maxOmittedNormalOffset},
      {"unstable_frames", unstable},
      {"seconds", seconds}};
}

int runBake(const BakeOpts& o) {
  const auto start = std::chrono::steady_clock::now();
  // The arguments and the scene, before anything is computed.
  const std::string ext = lower(fs::path(o.out).extension().string());
  if (ext != ".glb" && ext != ".gltf")
    return fail(kCmd, o.out + ": the output must be .glb or .gltf", kExitUsage);
  Expected<SceneFaceSource> src = loadSceneFace(o.scene);
  if (!src) return failAll(src.error().message, kExitUsage);
  const Scene& scene = src->scene;
  Expected<std::vector<int>> frames = bakeFrames(o, scene);
  if (!frames) return fail(kCmd, frames.error().message, kExitUsage);
  const fs::path outDir = fs::path(o.out).parent_path();
  std::error_code ec;
  if (!outDir.empty() && !fs::is_directory(outDir, ec))
    return fail(kCmd, o.out + ": the directory " + outDir.string() + " does not exist");

  FrameEvaluatorOptions eo;
  eo.tessellation.samplesPerPatch = o.density;
  eo.tessellation.wrinkleRefinement = o.refinement;
  eo.bulges = !o.noBulges;
  Expected<FrameEvaluator> evaluator = FrameEvaluator::create(scene, src->mask, eo);
  if (!evaluator) return failAll(withContext(evaluator.error(), o.scene).message, kExitUsage);

  GltfAnimationOptions go;
  go.fps = scene.fps;
  go.interpolation =
      o.interpolation == "step" ? MorphInterpolation::Step : MorphInterpolation::Linear;
  go.positionTolerance = o.tolerance;
  go.normalTolerance = o.normalTolerance;
  go.name = scene.face.isDefault() ? "mimic_default_face" : "mimic_face";
  go.metadata = {{"scene", fs::path(o.scene).filename().string()},
                 {"scene_frames", {scene.frameStart, scene.frameEnd}},
                 {"frame_spec", o.frames.empty() ? "scene range" : o.frames},
                 {"bulges", !o.noBulges},
                 {"mesh_density", o.density},
                 {"wrinkle_refinement", o.refinement}};
  // The base's normals by the formula of every frame's (area-weighted, from the positions),
  // not the tessellation's analytic ones: where the skin did not move, the normal offset is
  // then exactly zero and the target leaves the vertex out.
  TriMesh skin = evaluator->restMesh().mesh;
  skin.normals = computeVertexNormals(skin.positions, skin.triangles);
  Expected<MouthCavity> cavity = MouthCavity::create(evaluator->restMesh());
  if (!cavity) return fail(kCmd, cavity.error().message);
  // The skin's vertices, then the mouth cavity's (it moves with the lips: every frame has it).
  const FaceFile rest = faceFile(evaluator->restMesh(), skin, &*cavity);
  go.parts = rest.parts;
  Expected<GltfAnimationWriter> writer = GltfAnimationWriter::create(rest.mesh, go);
  if (!writer) return fail(kCmd, writer.error().message);

  const bool tty = ::isatty(STDERR_FILENO) == 1;
  std::vector<int> unstable;
  FrameResult result;
  std::vector<glm::vec3> own, positions, normals;  // the frame's skin and cavity
  for (size_t i = 0; i < frames->size(); ++i) {
    const int f = (*frames)[i];
    if (Status st = evaluator->evaluate(f, &result); !st)
      return fail(kCmd, o.scene + ": " + st.error().message);
    if (result.unstable) unstable.push_back(f);
    cavity->place(result.positions, &own);
    positions.assign(result.positions.begin(), result.positions.end());
    positions.insert(positions.end(), own.begin(), own.end());
    normals.assign(result.normals.begin(), result.normals.end());
    const std::vector<glm::vec3> ownNormals = cavity->normals(positions);
    normals.insert(normals.end(), ownNormals.begin(), ownNormals.end());
    if (Status st = writer->addFrame(f, positions, normals); !st)
      return fail(kCmd, st.error().message);
    progress(tty, i + 1, frames->size(), f);
  }
  Expected<GltfAnimationSummary> s = writer->write(o.out);
  if (!s) return fail(kCmd, s.error().message);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!unstable.empty())
    std::cerr << "mimic bake: warning: " << unstable.size()
              << " frame(s) hit the spring solver's substep limit (first: frame "
              << unstable.front() << "); the skin may be too stiff for the frame rate\n";
  const Json j = summaryJson(o, *s, *frames, scene, unstable, seconds);
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf(
        "wrote %s: %zu frames (%d-%d at %g fps), %zu vertices, %.2f MB; stored offsets: %.1f%% "
        "of positions, %.1f%% of normals; %.1f s\n",
        o.out.c_str(), s->frames, frames->front(), frames->back(), scene.fps, s->vertices,
        double(s->bytes) / 1e6, 100.0 * j["stored_position_fraction"].get<double>(),
        100.0 * j["stored_normal_fraction"].get<double>(), seconds);
  }
  return kExitOk;
}

}  // namespace

void addBakeCommand(CLI::App& app, CommandList& commands) {
  auto o = std::make_shared<BakeOpts>();
  CLI::App* sub = app.add_subcommand(
      "bake",
      "Bake a scene's animated face to glTF 2.0 (.glb/.gltf): the rest mesh, one morph target "
      "per frame and a weights animation");
  sub->add_option("SCENE", o->scene, "scene file (.mimic)")->required();
  sub->add_option("--out,-o", o->out, "output file, .glb or .gltf")->required();
  sub->add_option("--frames", o->frames,
                  "frames to bake: 1-120, 1-120x2, 5,8,10-12 (default: the scene's range)");
  sub->add_option("--interpolation", o->interpolation,
                  "between baked frames: linear (blend the positions) or step (hold)")
      ->check(CLI::IsMember({"linear", "step"}));
  sub->add_option("--tolerance", o->tolerance,
                  "mm: vertices that moved less from rest are left out of a frame's target")
      ->check(CLI::Range(0.0, 1000.0));
  sub->add_option("--normal-tolerance", o->normalTolerance, "the same for the normals' components")
      ->check(CLI::Range(0.0, 2.0));
  sub->add_option("--density", o->density, "mesh samples per spline patch")
      ->check(CLI::Range(1, 64));
  sub->add_option("--refinement", o->refinement, "extra density factor around wrinkle lines")
      ->check(CLI::Range(1, 16));
  sub->add_flag("--no-bulges", o->noBulges, "bake the simulated skin without wrinkle bulges");
  sub->add_flag("--json", o->json, "print the summary as JSON");
  commands.push_back({sub, [o] { return runBake(*o); }});
}

}  // namespace mimic::app
