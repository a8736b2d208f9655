#pragma once
// Recording a take: while recording, the values the Mapper gives the scene channels are
// sampled (once per UI frame, or per replayed frame), and at the end written into the
// scene's curves as keys, like automation writing in a DAW.
//
// Key reduction: each target's samples are a polyline in (time, value); the Ramer-Douglas-
// Peucker algorithm keeps the fewest of them such that the linear curve through the kept
// points stays within `tolerance` of every sample (a fraction of the range the take covered,
// so an age take in years and an amplitude take in [0, 1] reduce alike). The kept points
// become linear keys: a slow turn leaves a handful of keys, not one per report.
//
// Writing: in each recorded channel the keys inside the take's time span are replaced by the
// take's keys; a punch-in key one frame before the take holds the old curve's value there, so
// the curve before the take is unchanged. A channel that did not exist is created. Targets
// that are not scene channels ("playhead") are not recorded. The whole take is one
// SceneTake: apply() writes every channel or, on error, nothing; revert() restores the
// channels exactly, bit for bit (undo removes the whole take).

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "mimic/anim/scene.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

// Indices of the points RDP keeps (always the first and last), in order.
std::vector<size_t> reducePolyline(const std::vector<glm::dvec2>& points, double tolerance);

struct TakeOptions {
  double tolerance = 0.005;     // fraction of each target's recorded value range, > 0
  double punchInSeconds = 0.0;  // > 0: a key this long before the take keeps the old value
};

class SceneTake {
 public:
  Status apply(Scene& scene);
  void revert(Scene& scene);
  std::string label() const { return label_; }
  // target -> keys written (after reduction), and samples recorded.
  const std::map<std::string, size_t>& keysWritten() const { return keys_; }
  const std::map<std::string, size_t>& samplesRecorded() const { return samples_; }

 private:
  friend class TakeRecorder;
  std::map<std::string, std::vector<glm::dvec2>> reduced_;
  std::map<std::string, size_t> keys_;
  std::map<std::string, size_t> samples_;
  double punchIn_ = 0.0;
  std::vector<Channel> before_;
  bool applied_ = false;
  std::string label_;
};

class TakeRecorder {
 public:
  // A target's value at a time. A repeat of the last time replaces that sample; an earlier
  // time (the playhead looped back) is dropped, so a take is one pass. Non-channel targets
  // and non-finite values are ignored.
  void add(const std::string& target, double time, double value);
  bool empty() const { return samples_.empty(); }
  // The take so far, reduced; the recorder is left empty.
  std::unique_ptr<SceneTake> finish(const TakeOptions& options = {});

 private:
  std::map<std::string, std::vector<glm::dvec2>> samples_;
};

}  // namespace mimic::hid
