#include "mimic/hid/session.h"

#include <cmath>

namespace mimic::hid {

Expected<DeviceSession> DeviceSession::create(ReportDescriptor descriptor, const DeviceIdentity& id,
                                              const Profile& profile) {
  ControlDecoder decoder = ControlDecoder::create(std::move(descriptor), id.vendor, id.product);
  Expected<Mapper> mapper = Mapper::create(profile, decoder.controls());
  if (!mapper) return mapper.error();
  return DeviceSession(std::move(decoder), std::move(mapper).value());
}

void DeviceSession::report(std::span<const uint8_t> bytes, uint64_t microseconds) {
  if (Status s = decoder_.feed(bytes, microseconds, &pending_); !s) {
    ++bad_;
    lastError_ = s.error().message;
  }
}

MapperOutput DeviceSession::endFrame(double seconds) {
  coalesce(pending_);
  MapperOutput out = mapper_.update(pending_, seconds);
  frame_.swap(pending_);
  pending_.clear();
  return out;
}

void seedFromScene(Mapper& mapper, const Profile& profile, const Scene& scene, double time,
                   int frame) {
  const ChannelValues v = evaluateChannels(scene, time);
  auto seed = [&](const Binding& b) {
    if (b.target == "playhead") {
      mapper.setValue(b.target, frame);
      return;
    }
    const auto t = channelTargetFromString(b.target);
    if (!t) return;
    double value = 0.0;
    switch (t->kind) {
      case ChannelKind::Age:
        value = v.age;
        break;
      case ChannelKind::Action:
        value = v.actions.count(t->id) ? v.actions.at(t->id) : 0.0;
        break;
      case ChannelKind::Emphasis:
        value = v.emphasis.count(t->id) ? v.emphasis.at(t->id) : 1.0;
        break;
    }
    mapper.setValue(b.target, value);
  };
  for (const Binding& b : profile.bindings) seed(b);
  for (const Bank& bank : profile.banks)
    for (const Binding& b : bank.bindings) seed(b);
}

Expected<ReplaySummary> replayIntoScene(const HidRecording& recording, const Profile& profile,
                                        Scene& scene, const ReplayOptions& options) {
  Expected<ReportDescriptor> desc = parseReportDescriptor(recording.descriptor);
  if (!desc) return Error{"descriptor: " + desc.error().message};
  DeviceIdentity id;
  id.vendor = recording.vendor;
  id.product = recording.product;
  if (!desc->collections.empty()) {
    id.usagePage = usagePage(desc->collections[0].usage);
    id.usage = usageId(desc->collections[0].usage);
  }
  Expected<DeviceSession> session = DeviceSession::create(std::move(*desc), id, profile);
  if (!session) return session.error();

  ReplaySummary summary;
  summary.events = recording.events.size();
  const int start = options.startAtSceneStart ? scene.frameStart : options.startFrame;
  summary.firstFrame = summary.lastFrame = start;
  seedFromScene(session->mapper(), profile, scene, scene.frameTime(start), start);

  const double frameSeconds = 1.0 / scene.fps;
  TakeRecorder recorder;
  size_t next = 0;
  const uint64_t lastUs = recording.events.empty() ? 0 : recording.events.back().microseconds;
  const long long frames = (long long)std::floor(lastUs * 1e-6 / frameSeconds) + 1;
  if (frames > 10'000'000) return Error{"the recording is too long for the scene's frame rate"};
  for (long long k = 0; k < frames; ++k) {
    const uint64_t frameEndUs = uint64_t(std::llround((k + 1) * frameSeconds * 1e6));
    while (next < recording.events.size() && recording.events[next].microseconds < frameEndUs) {
      session->report(recording.events[next].bytes, recording.events[next].microseconds);
      ++next;
    }
    const int frame = start + int(k);
    const MapperOutput out = session->endFrame(frameSeconds);
    for (const ParameterChange& c : out.changes)
      recorder.add(c.target, scene.frameTime(frame), c.value);
    summary.commands.insert(summary.commands.end(), out.commands.begin(), out.commands.end());
    summary.lastFrame = frame;
  }
  summary.badReports = session->badReports();
  TakeOptions takeOptions = options.take;
  if (takeOptions.punchInSeconds <= 0.0) takeOptions.punchInSeconds = frameSeconds;
  summary.take = recorder.finish(takeOptions);
  if (Status s = summary.take->apply(scene); !s) return s.error();
  summary.samples = summary.take->samplesRecorded();
  summary.keys = summary.take->keysWritten();
  return summary;
}

}  // namespace mimic::hid
