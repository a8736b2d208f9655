// libFuzzer target for the scene parser (mimic::parseScene): JSON from outside.
// Any input must give either a scene that passes validateScene or an Error; never a crash.
// A parsed scene must also serialise and parse back to the same scene (the exact round trip
// saveScene promises), and its channels must evaluate across the frame range.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mimic/anim/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path base = "/fuzz/shots";
  mimic::Expected<mimic::Scene> scene = mimic::parseScene(text, "fuzz.mimic", base);
  if (!scene) return 0;
  if (!mimic::validateScene(*scene).ok()) std::abort();  // parseScene promised a valid scene
  const std::string written = mimic::serializeScene(*scene, base);
  mimic::Expected<mimic::Scene> back = mimic::parseScene(written, "written.mimic", base);
  if (!back || !(*back == *scene)) std::abort();
  if (mimic::serializeScene(*back, base) != written) std::abort();
  const double times[] = {
      scene->frameTime(scene->frameStart), scene->frameTime(scene->frameEnd), -1.0, 0.0, 0.5, 1e6};
  for (double t : times) (void)mimic::evaluateChannels(*scene, t);
  return 0;
}
