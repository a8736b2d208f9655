// libFuzzer target for the HID report descriptor parser and input report decoder
// (mimic::hid::parseReportDescriptor, decodeInputReport): descriptors come from devices.
// Any input must give a descriptor or an Error, never a crash or an out-of-bounds read. The
// first byte picks a split: the rest up to it is the descriptor, what follows is fed to the
// decoder as input reports (one per declared input report, filled from the tail), so both
// halves see attacker bytes.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "mimic/hid/controls.h"
#include "mimic/hid/report_descriptor.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t split = std::min<size_t>(size - 1, size_t(data[0]) * 4);
  const std::span<const uint8_t> desc(data + 1, split);
  const std::span<const uint8_t> tail(data + 1 + split, size - 1 - split);
  mimic::Expected<mimic::hid::ReportDescriptor> d = mimic::hid::parseReportDescriptor(desc);
  if (!d) return 0;
  for (const mimic::hid::Field& f : d->fields) {
    const mimic::hid::Report* r = d->findReport(f.kind, f.reportId);
    if (!r || f.bitOffset + uint64_t(f.reportSize) * f.reportCount > r->bits) std::abort();
    if (!f.isPadding() && f.isVariable())
      for (uint32_t e = 0; e < std::min<uint32_t>(f.reportCount, 4); ++e) (void)f.elementUsage(e);
  }
  for (const mimic::hid::Report& r : d->reports) {
    if (r.kind != mimic::hid::ReportKind::Input) continue;
    std::vector<uint8_t> report(r.bytes(d->usesReportIds));
    for (size_t i = 0; i < report.size(); ++i) report[i] = tail.empty() ? 0 : tail[i % tail.size()];
    if (d->usesReportIds) report[0] = r.id;
    if (!mimic::hid::decodeInputReport(*d, report)) std::abort();  // a full report must decode
    // The tail itself, as a report of any length, decodes or fails cleanly.
    (void)mimic::hid::decodeInputReport(*d, tail);
  }
  // The same reports through the control layer, with and without the Shuttle quirks.
  for (uint16_t product : {uint16_t(0x0020), uint16_t(0x1234)}) {
    mimic::hid::ControlDecoder c = mimic::hid::ControlDecoder::create(*d, 0x0b33, product);
    std::vector<mimic::hid::ControlEvent> events;
    for (const mimic::hid::Report& r : d->reports) {
      if (r.kind != mimic::hid::ReportKind::Input) continue;
      std::vector<uint8_t> report(r.bytes(d->usesReportIds));
      for (int pass = 0; pass < 3; ++pass) {
        for (size_t i = 0; i < report.size(); ++i)
          report[i] = tail.empty() ? uint8_t(pass) : uint8_t(tail[(i + pass) % tail.size()]);
        if (d->usesReportIds) report[0] = r.id;
        if (!c.feed(report, pass, &events)) std::abort();
      }
    }
    for (const mimic::hid::ControlEvent& e : events)
      if (e.control >= c.controls().size() || !std::isfinite(e.value)) std::abort();
    mimic::hid::coalesce(events);
  }
  return 0;
}
