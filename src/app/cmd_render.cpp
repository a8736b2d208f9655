// mimic render SCENE [--frames SPEC] [--size WxH] [--out PATTERN]: batch rendering of a scene's
// frames to PNG or OpenEXR files (docs/rendering.md, "Batch rendering"), through ShotRenderer.
//
// Everything that can be checked is checked before the first frame, with exit code 2: the
// scene (every problem with its JSON path), its mask and channel targets, the frame spec, the
// size, the output pattern. Then each frame is evaluated, drawn and written atomically; a
// frame that fails is reported and the others still render; exit code 1 if any failed.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "face_source.h"
#include "image_size.h"
#include "mimic/anim/frame_spec.h"
#include "mimic/anim/output_pattern.h"
#include "mimic/anim/scene.h"
#ifdef MIMIC_HAVE_RENDER
#include "mimic/anim/frame_evaluator.h"
#include "mimic/render/shot_renderer.h"
#endif
#include "render_progress.h"

namespace mimic::app {
namespace {

namespace fs = std::filesystem;
constexpr const char* kName = "render";

struct RenderOpts {
  std::string scene;
  std::string frames;  // empty: the scene's range
  std::string size = "1280x720";
  std::string out;  // empty: out/<scene stem>_####.png
  std::string progress = "auto";
  int samples = 4;
  int density = TessellationOptions{}.samplesPerPatch;
  int refinement = TessellationOptions{}.wrinkleRefinement;
  bool skipExisting = false;
  bool dryRun = false;
};

// Every line of a multi-line error (the scene loader reports one problem per line).
int failAll(const std::string& message, int code) {
  std::istringstream lines(message);
  std::string line;
  while (std::getline(lines, line)) fail(kName, line, code);
  return code;
}

std::string defaultPattern(const std::string& scene) {
  return "out/" + fs::path(scene).stem().string() + "_####.png";
}

// What the command renders, all checked.
struct Plan {
  SceneFaceSource source;
  std::vector<int> frames;
  OutputPattern pattern;
  int width = 0, height = 0;
  ProgressMode progress = ProgressMode::Auto;
};

Expected<Plan> makePlan(const RenderOpts& o) {
  Plan plan;
  if (!parseProgressMode(o.progress, &plan.progress))
    return Error{"--progress: expected auto, tty, lines or json, got '" + o.progress + "'"};
  const std::optional<std::pair<int, int>> size = parseImageSize(o.size);
  if (!size) return Error{"--size: expected WIDTHxHEIGHT in 1..16384, got '" + o.size + "'"};
  std::tie(plan.width, plan.height) = *size;
  Expected<OutputPattern> pattern =
      parseOutputPattern(o.out.empty() ? defaultPattern(o.scene) : o.out);
  if (!pattern) return withContext(pattern.error(), "--out");
  plan.pattern = std::move(*pattern);

  Expected<SceneFaceSource> source = loadSceneFace(o.scene);
  if (!source) return source.error();
  plan.source = std::move(*source);
  const Scene& scene = plan.source.scene;
  const WrinkleMask& mask = plan.source.mask;
  std::vector<std::string> actions, wrinkles;
  for (const FacialAction& a : mask.actions) actions.push_back(a.id);
  for (const Wrinkle& w : mask.wrinkles) wrinkles.push_back(w.id);
  if (Status st = validateSceneTargets(scene, actions, wrinkles, o.scene); !st) return st.error();

  if (o.frames.empty()) {
    for (int f = scene.frameStart; f <= scene.frameEnd; ++f) plan.frames.push_back(f);
  } else {
    Expected<std::vector<int>> frames = parseFrameSpec(o.frames);
    if (!frames) return withContext(frames.error(), "--frames");
    plan.frames = std::move(*frames);
  }
  for (int f : plan.frames)
    if (f < scene.frameStart)
      return Error{"--frames: frame " + std::to_string(f) + " is before the scene's first frame " +
                   std::to_string(scene.frameStart) + " (" + o.scene + ": /frames)"};
  if (Status st = plan.pattern.checkFrames(plan.frames); !st)
    return withContext(st.error(), "--out");
  return plan;
}

void printDryRun(const Plan& plan, ProgressMode mode) {
  for (size_t i = 0; i < plan.frames.size(); ++i) {
    const std::string file = plan.pattern.path(plan.frames[i]).string();
    if (mode == ProgressMode::Json)
      std::cout << nlohmann::ordered_json{{"event", "plan"},
                                          {"frame", plan.frames[i]},
                                          {"index", i},
                                          {"total", plan.frames.size()},
                                          {"file", file}}
                       .dump()
                << "\n";
    else
      std::cout << plan.frames[i] << " " << file << "\n";
  }
}

#ifdef MIMIC_HAVE_RENDER

using Clock = std::chrono::steady_clock;

FrameReport renderOne(ShotRenderer& shot, int frame, const fs::path& file, bool skipExisting,
                      ShotFrame* work) {
  FrameReport report;
  report.frame = frame;
  report.file = file.string();
  if (skipExisting && fs::exists(file)) {  // written atomically, so complete
    report.status = FrameStatus::Skipped;
    return report;
  }
  const Clock::time_point start = Clock::now();
  Status st = shot.renderFrame(frame, work);
  if (st) st = shot.writeFrame(file, work);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const ShotFrameTimings& t = work->timings;
  report.simulation = t.evaluation.simulation;
  report.bulge = t.evaluation.bulge;
  report.normals = t.evaluation.normals;
  report.draw = t.draw;
  report.readBack = t.readBack;
  report.write = t.write;
  report.warmupFrames = work->evaluated.warmupFrames;
  report.unstable = work->evaluated.unstable;
  if (!st) {
    report.status = FrameStatus::Failed;
    report.error = st.error().message;
  }
  return report;
}

int runRender(const RenderOpts& o) {
  Expected<Plan> plan = makePlan(o);
  if (!plan) return failAll(plan.error().message, kExitUsage);
  if (o.dryRun) {
    printDryRun(*plan, resolveProgressMode(plan->progress));
    return kExitOk;
  }
  FrameEvaluatorOptions evalOptions;
  evalOptions.tessellation.samplesPerPatch = o.density;
  evalOptions.tessellation.wrinkleRefinement = o.refinement;
  Expected<FrameEvaluator> evaluator =
      FrameEvaluator::create(plan->source.scene, plan->source.mask, evalOptions);
  if (!evaluator) return failAll(withContext(evaluator.error(), o.scene).message, kExitUsage);

  ShotRenderOptions shotOptions;
  shotOptions.width = plan->width;
  shotOptions.height = plan->height;
  shotOptions.samples = o.samples;
  shotOptions.format = plan->pattern.format;
  Expected<std::unique_ptr<ShotRenderer>> shot =
      ShotRenderer::create(std::move(*evaluator), shotOptions);
  if (!shot) return fail(kName, shot.error().message);

  RenderProgress progress(plan->progress, plan->frames.size(), std::cout);
  ShotFrame work;
  for (int frame : plan->frames)
    progress.report(renderOne(**shot, frame, plan->pattern.path(frame), o.skipExisting, &work));
  return progress.finish().empty() ? kExitOk : kExitFailure;
}

#else

int runRender(const RenderOpts& o) {
  Expected<Plan> plan = makePlan(o);
  if (!plan) return failAll(plan.error().message, kExitUsage);
  if (o.dryRun) {
    printDryRun(*plan, ProgressMode::Lines);
    return kExitOk;
  }
  return fail(kName, "this mimic was built without the renderer (MIMIC_BUILD_RENDER=OFF)");
}

#endif

}  // namespace

void addRenderCommand(CLI::App& app, CommandList& commands) {
  auto o = std::make_shared<RenderOpts>();
  CLI::App* sub = app.add_subcommand(
      kName, "Render a scene's frames to PNG or OpenEXR files (headless OpenGL)");
  sub->add_option("SCENE", o->scene, "scene file (.mimic)")->required();
  sub->add_option("--frames,-f", o->frames,
                  "frames: 1-120, 1-120x2, 5,8,10-12 (default: the scene's range)");
  sub->add_option("--size,-s", o->size, "image size WIDTHxHEIGHT (default 1280x720)");
  sub->add_option("--out,-o", o->out,
                  "file pattern, '#'s = zero-padded frame number, .png or .exr "
                  "(default out/<scene>_####.png)");
  sub->add_option("--progress", o->progress,
                  "auto (tty on a terminal, else lines), tty, lines or json");
  sub->add_option("--samples", o->samples, "multisample anti-aliasing samples (default 4)")
      ->check(CLI::Range(1, 16));
  sub->add_option("--density", o->density, "mesh samples per spline patch")
      ->check(CLI::Range(1, 64));
  sub->add_option("--refinement", o->refinement, "extra density factor around wrinkle lines")
      ->check(CLI::Range(1, 16));
  sub->add_flag("--skip-existing", o->skipExisting,
                "leave frames whose file exists (a retried farm task renders only the rest)");
  sub->add_flag("--dry-run", o->dryRun, "check everything, print each frame's file, render none");
  commands.push_back({sub, [o]() -> int { return runRender(*o); }});
}

}  // namespace mimic::app
