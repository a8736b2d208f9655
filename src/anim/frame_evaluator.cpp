#include "mimic/anim/frame_evaluator.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <string>

namespace mimic {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

Status FrameEvaluatorOptions::validate() const {
  if (Status st = tessellation.validate(); !st) return st;
  if (Status st = bulge.validate(); !st) return st;
  if (Status st = settle.validate(); !st) return st;
  if (checkpointInterval < 0) return Error{"checkpoint interval must be >= 0 frames"};
  return {};
}

FrameEvaluator::FrameEvaluator(Scene scene, FrameEvaluatorOptions options, FaceRig rig,
                               std::optional<WrinkleBulge> bulge)
    : scene_(std::move(scene)),
      options_(std::move(options)),
      rig_(std::move(rig)),
      bulge_(std::move(bulge)),
      ageModel_(skinAgeParameters(scene_.skin)),
      simulated_(scene_.frameStart - 1) {}

Expected<FrameEvaluator> FrameEvaluator::create(const Scene& scene, const WrinkleMask& mask,
                                                const FrameEvaluatorOptions& options) {
  if (Status st = options.validate(); !st) return st.error();
  if (Status st = validateScene(scene); !st) return st.error();
  if (Status st = validateSceneTargets(scene, mask.actionIds(), mask.wrinkleIds()); !st)
    return st.error();
  FaceRigOptions rigOptions;
  rigOptions.tessellation = options.tessellation;
  rigOptions.springs = springModelOptions(scene.skin);
  rigOptions.solver = springSolverOptions(scene.skin);
  Expected<FaceRig> rig = FaceRig::create(mask, rigOptions);
  if (!rig) return rig.error();
  std::optional<WrinkleBulge> bulge;
  if (options.bulges) {
    Expected<WrinkleBulge> b = WrinkleBulge::create(rig->restMesh(), mask, options.bulge);
    if (!b) return b.error();
    bulge = std::move(*b);
  }
  return FrameEvaluator(scene, options, std::move(*rig), std::move(bulge));
}

void FrameEvaluator::evaluateChannelsAt(int frame, FrameResult* out) const {
  out->frame = frame;
  out->time = scene_.frameTime(frame);
  out->values = evaluateChannels(scene_, out->time);
  const WrinkleMask& mask = rig_.mask();
  out->amplitudes.assign(mask.actions.size(), 0.0);
  out->clampedAmplitudes = 0;
  for (size_t i = 0; i < mask.actions.size(); ++i) {
    const auto it = out->values.actions.find(mask.actions[i].id);
    if (it == out->values.actions.end()) continue;
    double a = it->second;
    const double clamped = std::isfinite(a) ? std::clamp(a, 0.0, kMaxActionAmplitude) : 0.0;
    if (clamped != a) ++out->clampedAmplitudes;
    it->second = clamped;
    out->amplitudes[i] = clamped;
  }
}

void FrameEvaluator::rewindTo(int frame) {
  // The latest checkpoint at or before the frame; the start when there is none.
  auto it = std::upper_bound(checkpoints_.begin(), checkpoints_.end(), frame,
                             [](int f, const Checkpoint& c) { return f < c.frame; });
  if (it == checkpoints_.begin()) {
    rig_.resetToRest();
    simulated_ = scene_.frameStart - 1;
    return;
  }
  --it;
  [[maybe_unused]] const Status st = rig_.restoreState(it->state);
  assert(st.ok());
  simulated_ = it->frame;
}

void FrameEvaluator::keepCheckpoint() {
  if (options_.checkpointInterval <= 0) return;
  if ((simulated_ - scene_.frameStart) % options_.checkpointInterval != 0) return;
  if (!checkpoints_.empty() && checkpoints_.back().frame >= simulated_) return;
  checkpoints_.push_back({simulated_, rig_.saveState()});
}

bool FrameEvaluator::simulateTo(int frame, FrameResult* out) {
  bool stable = true;
  FrameResult channels;
  while (simulated_ < frame) {
    const int next = simulated_ + 1;
    evaluateChannelsAt(next, &channels);
    // Clamped amplitudes are in range, so the rig accepts them.
    [[maybe_unused]] const Status st = rig_.setAmplitudes(channels.amplitudes);
    assert(st.ok());
    if (next == scene_.frameStart) {
      // The shot opens at rest under its first frame's forces, not mid-way into them.
      rig_.resetToRest();
      rig_.settle(options_.settle);
    } else {
      stable = !rig_.advance(float(1.0 / scene_.fps)).clamped && stable;
    }
    simulated_ = next;
    if (next != frame) ++out->warmupFrames;
    keepCheckpoint();
  }
  return stable;
}

Status FrameEvaluator::evaluate(int frame, FrameResult* out) {
  assert(out);
  if (frame < scene_.frameStart)
    return Error{"frame " + std::to_string(frame) + " is before the scene's first frame " +
                 std::to_string(scene_.frameStart)};
  out->warmupFrames = 0;
  out->restarted = false;
  out->timings = {};
  auto start = Clock::now();
  if (simulated_ > frame) {
    rewindTo(frame);
    out->restarted = true;
  }
  out->unstable = !simulateTo(frame, out);
  evaluateChannelsAt(frame, out);
  out->positions = rig_.positions();
  out->timings.simulation = secondsSince(start);

  start = Clock::now();
  out->bulge = BulgeSummary{};
  if (bulge_) {
    BulgeParams params;
    params.age = out->values.age;
    params.skin = ageModel_;
    const WrinkleMask& mask = rig_.mask();
    params.emphasis.resize(mask.wrinkles.size());
    for (size_t w = 0; w < mask.wrinkles.size(); ++w) {
      const auto it = out->values.emphasis.find(mask.wrinkles[w].id);
      params.emphasis[w] =
          it == out->values.emphasis.end() ? mask.wrinkles[w].emphasis : std::max(0.0, it->second);
    }
    out->bulge = bulge_->apply(out->positions, params);
    if (!out->bulge.ok)
      return Error{"frame " + std::to_string(frame) + ": wrinkle bulges: " + out->bulge.message};
  }
  out->timings.bulge = secondsSince(start);

  start = Clock::now();
  out->normals = computeVertexNormals(out->positions, restMesh().mesh.triangles);
  out->timings.normals = secondsSince(start);
  return {};
}

Expected<FrameResult> FrameEvaluator::evaluate(int frame) {
  FrameResult result;
  if (Status st = evaluate(frame, &result); !st) return st.error();
  return result;
}

void FrameEvaluator::meshOf(const FrameResult& result, TriMesh* mesh) const {
  assert(mesh && result.positions.size() == restMesh().mesh.vertexCount());
  const TriMesh& rest = restMesh().mesh;
  if (mesh->triangles != rest.triangles) mesh->triangles = rest.triangles;
  if (mesh->uvs.size() != rest.uvs.size()) mesh->uvs = rest.uvs;
  mesh->positions = result.positions;
  mesh->normals = result.normals;
}

}  // namespace mimic
