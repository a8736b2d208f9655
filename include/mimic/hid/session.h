#pragma once
// DeviceSession: the path every control movement takes, from a live device or a recording:
// raw input reports -> ControlDecoder (named controls, quirks) -> per-frame coalescing ->
// Mapper (profile bindings) -> parameter changes and commands. The viewer feeds it the
// reports its DeviceManager queue yields each UI frame; `mimic hid replay` feeds it a
// hid-recorder file, frame by frame at the scene's rate, so both give the same result.
//
// replayIntoScene() is that replay: the recording's events are grouped into the frames of
// `scene` from options.startFrame on (an event at t seconds falls in frame startFrame +
// floor(t * fps)), every channel change the profile makes is sampled once per frame into a
// TakeRecorder, and the take (key-reduced, take.h) is applied to the scene as one SceneTake.
// Channel values start from the scene's curves at the start frame. Reports the descriptor
// does not declare are counted and skipped, as a live device's would be.

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mimic/anim/scene.h"
#include "mimic/hid/controls.h"
#include "mimic/hid/mapping.h"
#include "mimic/hid/recording.h"
#include "mimic/hid/take.h"
#include "mimic/util/expected.h"

namespace mimic::hid {

class DeviceSession {
 public:
  static Expected<DeviceSession> create(ReportDescriptor descriptor, const DeviceIdentity& id,
                                        const Profile& profile);

  // One raw report; a bad one is counted in badReports() and otherwise ignored.
  void report(std::span<const uint8_t> bytes, uint64_t microseconds);
  // Ends a UI frame of `seconds`: the frame's events coalesced and mapped.
  MapperOutput endFrame(double seconds);
  // The last frame's control events, coalesced (what learn mode watches).
  const std::vector<ControlEvent>& frameEvents() const { return frame_; }

  ControlDecoder& decoder() { return decoder_; }
  Mapper& mapper() { return mapper_; }
  const Mapper& mapper() const { return mapper_; }
  size_t badReports() const { return bad_; }
  const std::string& lastError() const { return lastError_; }

 private:
  DeviceSession(ControlDecoder d, Mapper m) : decoder_(std::move(d)), mapper_(std::move(m)) {}
  ControlDecoder decoder_;
  Mapper mapper_;
  std::vector<ControlEvent> pending_;
  std::vector<ControlEvent> frame_;
  size_t bad_ = 0;
  std::string lastError_;
};

// Sets every channel target the profile binds to its value in `scene` at `time` (an unkeyed
// action is 0, an unkeyed emphasis 1, age the scene's age), and the playhead to `frame`.
void seedFromScene(Mapper& mapper, const Profile& profile, const Scene& scene, double time,
                   int frame);

struct ReplayOptions {
  int startFrame = 0;
  bool startAtSceneStart = true;  // true: startFrame is scene.frameStart
  TakeOptions take;               // punchInSeconds 0 means one frame
};

struct ReplaySummary {
  size_t events = 0;
  size_t badReports = 0;
  int firstFrame = 0;
  int lastFrame = 0;
  std::map<std::string, size_t> samples;  // channel target -> samples recorded
  std::map<std::string, size_t> keys;     // channel target -> keys written
  std::vector<std::string> commands;      // commands the profile fired, in order
  std::unique_ptr<SceneTake> take;        // applied to the scene; revert() undoes it
};

Expected<ReplaySummary> replayIntoScene(const HidRecording& recording, const Profile& profile,
                                        Scene& scene, const ReplayOptions& options = {});

}  // namespace mimic::hid
