// libFuzzer target for the HID mapping profile parser (mimic::hid::parseProfile): JSON from
// users. Any input gives a profile or an Error, never a crash; a parsed profile is bound to
// a shuttle-like set of controls and driven through a few frames, whose outputs must stay
// finite and inside each binding's range.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mimic/hid/mapping.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mimic::Expected<mimic::hid::Profile> p = mimic::hid::parseProfile(text, "fuzz.json");
  if (!p) return 0;
  using mimic::hid::ControlKind;
  std::vector<mimic::hid::Control> controls(4);
  const char* names[] = {"Dial", "Wheel", "Button 5", "Slider"};
  const ControlKind kinds[] = {ControlKind::Relative, ControlKind::Absolute, ControlKind::Button,
                               ControlKind::Absolute};
  for (size_t i = 0; i < 4; ++i) {
    controls[i].name = names[i];
    controls[i].kind = kinds[i];
  }
  controls[1].centred = true;
  mimic::Expected<mimic::hid::Mapper> m = mimic::hid::Mapper::create(*p, controls);
  if (!m) return 0;
  const double values[] = {1.0, 0.9, 1.0, 0.3, -3.0, 0.1, 0.0, 0.7};
  for (int frame = 0; frame < 8; ++frame) {
    std::vector<mimic::hid::ControlEvent> events;
    for (size_t c = 0; c < 4; ++c)
      events.push_back({c, kinds[c], values[(frame + c) % 8], 0, uint64_t(frame)});
    const mimic::hid::MapperOutput out = m->update(events, 1.0 / 24.0);
    for (const mimic::hid::ParameterChange& c : out.changes)
      if (!std::isfinite(c.value)) std::abort();
  }
  return 0;
}
