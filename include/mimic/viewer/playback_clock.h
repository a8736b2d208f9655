#pragma once
// PlaybackClock: how far timeline playback moves in real time. The playhead advances by the
// wall-clock time that passed, in whole frames of the scene's fps; when a displayed frame takes
// longer than a frame to compute, the next one advances several frames at once (the frames in
// between are dropped: simulated, never shown) rather than the clock slowing down.
//
// Contract. advance(elapsed, fps) takes the real seconds since the previous displayed frame
// (>= 0, finite) and fps > 0, and returns how many whole frames the playhead moves now; the
// fraction of a frame left over carries to the next call, so the frames advanced over any run
// of calls are floor(total elapsed * fps) (to rounding). It counts, since start(), the frames
// advanced and the frames shown (calls that advanced at least one), so the frame-time overlay can
// say how many were dropped.

namespace mimic {

class PlaybackClock {
 public:
  void start() { *this = PlaybackClock{}; }
  int advance(double elapsed, double fps);

  int advanced() const { return advanced_; }  // frames since start()
  int shown() const { return shown_; }        // displayed frames that moved the playhead
  int dropped() const { return advanced_ - shown_; }
  int lastStep() const { return lastStep_; }  // frames the last advance() moved

 private:
  double carry_ = 0.0;  // frames, in [0, 1)
  int advanced_ = 0, shown_ = 0, lastStep_ = 0;
};

}  // namespace mimic
