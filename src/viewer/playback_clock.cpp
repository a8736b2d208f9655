#include "mimic/viewer/playback_clock.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace mimic {

int PlaybackClock::advance(double elapsed, double fps) {
  assert(fps > 0.0 && std::isfinite(elapsed) && elapsed >= 0.0);
  lastStep_ = 0;
  // Frames are counted in frames, not seconds, so that 1 / fps steps add up exactly.
  const double due = carry_ + elapsed * fps;
  // A hair below a whole frame counts as the frame (a clock of exactly 1 / fps must step each
  // time despite rounding).
  const double whole = std::min(std::floor(due + 1e-9), 1e6);
  carry_ = std::clamp(due - whole, 0.0, 1.0 - 1e-9);
  lastStep_ = int(whole);
  advanced_ += lastStep_;
  if (lastStep_ > 0) ++shown_;
  return lastStep_;
}

}  // namespace mimic
