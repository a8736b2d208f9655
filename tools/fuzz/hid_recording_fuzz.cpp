// libFuzzer target for the hid-recorder text reader (mimic::hid::parseHidRecording): files
// from users. Any input gives a recording or an Error; a recording written back must read
// back equal (serializeHidRecording's promise).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mimic/hid/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mimic::Expected<mimic::hid::HidRecording> rec = mimic::hid::parseHidRecording(text, "fuzz.hid");
  if (!rec) return 0;
  // Names and paths with line breaks or leading blanks cannot round-trip; the reader never
  // makes them (it reads one line and strips leading blanks).
  const std::string written = mimic::hid::serializeHidRecording(*rec);
  mimic::Expected<mimic::hid::HidRecording> back =
      mimic::hid::parseHidRecording(written, "written.hid");
  if (!back || !(*back == *rec)) std::abort();
  return 0;
}
