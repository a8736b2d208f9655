// libFuzzer target for the landmark parser (mimic::parseLandmarks): JSON from outside.
// Any input must give either landmarks that pass checkLandmarks and round-trip through
// serializeLandmarks, or an Error; never a crash.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mimic/transfer/landmarks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mimic::Expected<mimic::Landmarks> lm = mimic::parseLandmarks(text, "fuzz.json");
  if (!lm) return 0;
  if (!mimic::checkLandmarks(*lm).ok()) std::abort();  // parseLandmarks promised valid ones
  mimic::Expected<mimic::Landmarks> back =
      mimic::parseLandmarks(mimic::serializeLandmarks(*lm), "fuzz.json");
  if (!back || back->ids != lm->ids || back->positions != lm->positions) std::abort();
  return 0;
}
