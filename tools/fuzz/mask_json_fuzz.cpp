// libFuzzer target for the wrinkle-mask parser (mimic::parseMask): JSON from outside.
// Any input must give either a mask that passes validateMask or an Error; never a crash.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mimic/mask/mask_io.h"
#include "mimic/mask/mask_tessellation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mimic::Expected<mimic::WrinkleMask> mask = mimic::parseMask(text, "fuzz.json");
  if (!mask) return 0;
  if (!mimic::validateMask(*mask).ok()) std::abort();  // parseMask promised a valid mask
  // A parsed mask must also tessellate and serialise without trouble (kept small).
  if (mask->grid.nu * mask->grid.nv <= 400) {
    mimic::TessellationOptions o;
    o.samplesPerPatch = 1;
    o.wrinkleRefinement = 1;
    (void)mimic::tessellateMask(*mask, o);
    (void)mimic::serializeMask(*mask);
  }
  return 0;
}
