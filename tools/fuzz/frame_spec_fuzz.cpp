// libFuzzer target for the frame-spec parser (mimic::parseFrameSpec): `--frames` text from the
// command line. Any input gives frames or an Error, never a crash. Frames that parse must be
// non-empty, distinct, within the limits, and the same frames written as a plain list must
// parse back to the same vector (the order the spec listed them in is kept).
#include <cstdint>
#include <cstdlib>
#include <string>
#include <unordered_set>

#include "mimic/anim/frame_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string spec(reinterpret_cast<const char*>(data), size);
  mimic::Expected<std::vector<int>> frames = mimic::parseFrameSpec(spec);
  if (!frames) {
    if (frames.error().message.empty()) std::abort();
    return 0;
  }
  if (frames->empty() || frames->size() > size_t(mimic::kMaxFrameSpecCount)) std::abort();
  std::unordered_set<int> seen;
  for (int f : *frames) {
    if (f < -mimic::kMaxFrameSpecFrame || f > mimic::kMaxFrameSpecFrame) std::abort();
    if (!seen.insert(f).second) std::abort();
  }
  if (frames->size() > 2000) return 0;  // keep each run fast
  std::string list;
  for (int f : *frames) list += (list.empty() ? "" : ",") + std::to_string(f);
  mimic::Expected<std::vector<int>> back = mimic::parseFrameSpec(list);
  if (!back || *back != *frames) std::abort();
  return 0;
}
