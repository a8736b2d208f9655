#include "mimic/hid/recording.h"

#include <charconv>
#include <cstdio>
#include <sstream>

#include "mimic/hid/report_descriptor.h"
#include "mimic/util/atomic_file.h"

namespace mimic::hid {
namespace {

// Whitespace-separated tokens of one line.
std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

template <class T>
bool parseNumber(std::string_view s, int base, T* out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *out, base);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// "<count> <hex bytes...>" starting at token `first`.
Status readBytes(const std::vector<std::string_view>& t, size_t first, size_t limit,
                 std::vector<uint8_t>* out) {
  size_t count = 0;
  if (t.size() <= first || !parseNumber(t[first], 10, &count))
    return Error{"missing or bad byte count"};
  if (count > limit)
    return Error{"byte count " + std::to_string(count) + " is over the limit of " +
                 std::to_string(limit)};
  const size_t given = t.size() - first - 1;
  if (given != count)
    return Error{"declares " + std::to_string(count) + " bytes, " + std::to_string(given) +
                 " given"};
  out->clear();
  for (size_t i = first + 1; i < t.size(); ++i) {
    unsigned v = 0;
    if (t[i].size() > 2 || !parseNumber(t[i], 16, &v))
      return Error{"'" + std::string(t[i]) + "' is not a hex byte"};
    out->push_back(uint8_t(v));
  }
  return {};
}

// "SSSSSS.UUUUUU" -> microseconds.
bool parseTimestamp(std::string_view s, uint64_t* us) {
  const size_t dot = s.find('.');
  if (dot == std::string_view::npos) return false;
  uint64_t sec = 0, frac = 0;
  const std::string_view fs = s.substr(dot + 1);
  if (!parseNumber(s.substr(0, dot), 10, &sec) || fs.size() != 6 || !parseNumber(fs, 10, &frac))
    return false;
  if (sec > 1'000'000'000'000ull) return false;
  *us = sec * 1'000'000 + frac;
  return true;
}

std::string hexBytes(const std::vector<uint8_t>& bytes) {
  std::string s = std::to_string(bytes.size());
  char buf[4];
  for (uint8_t b : bytes) {
    std::snprintf(buf, sizeof buf, " %02x", b);
    s += buf;
  }
  return s;
}

}  // namespace

Expected<HidRecording> parseHidRecording(const std::string& text, const std::string& sourceName) {
  HidRecording rec;
  bool haveDescriptor = false;
  bool otherDevice = false;  // after "D: n" with n != 0, lines belong to another device
  std::istringstream in(text);
  std::string line;
  size_t lineNo = 0;
  auto fail = [&](const std::string& message) {
    return Error{sourceName + ":" + std::to_string(lineNo) + ": " + message};
  };
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string_view> t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string_view kind = t[0];
    if (kind == "D:") {
      unsigned index = 0;
      if (t.size() != 2 || !parseNumber(t[1], 10, &index)) return fail("D: needs one device index");
      otherDevice = index != 0;
      continue;
    }
    if (otherDevice) continue;
    if (kind == "N:") {
      const size_t start = line.find("N:") + 2;
      rec.name = line.substr(std::min(line.size(), line.find_first_not_of(" \t", start)));
    } else if (kind == "P:") {
      const size_t start = line.find("P:") + 2;
      rec.phys = line.substr(std::min(line.size(), line.find_first_not_of(" \t", start)));
    } else if (kind == "I:") {
      uint32_t bus = 0, vendor = 0, product = 0;
      if (t.size() != 4 || !parseNumber(t[1], 16, &bus) || !parseNumber(t[2], 16, &vendor) ||
          !parseNumber(t[3], 16, &product) || vendor > 0xFFFF || product > 0xFFFF)
        return fail("I: needs bus, vendor and product in hexadecimal (\"I: 3 0b33 0020\")");
      rec.bus = bus;
      rec.vendor = uint16_t(vendor);
      rec.product = uint16_t(product);
    } else if (kind == "R:") {
      if (haveDescriptor) return fail("a second R: line (one device per file)");
      if (Status s = readBytes(t, 1, kMaxDescriptorBytes, &rec.descriptor); !s)
        return fail("R: " + s.error().message);
      haveDescriptor = true;
    } else if (kind == "E:") {
      if (!haveDescriptor) return fail("E: line before the R: descriptor line");
      HidEvent e;
      if (t.size() < 2 || !parseTimestamp(t[1], &e.microseconds))
        return fail("E: needs a timestamp seconds.microseconds (\"000012.345678\")");
      if (!rec.events.empty() && e.microseconds < rec.events.back().microseconds)
        return fail("E: timestamp goes back in time");
      if (Status s = readBytes(t, 2, kMaxReportBytes, &e.bytes); !s)
        return fail("E: " + s.error().message);
      rec.events.push_back(std::move(e));
    } else {
      return fail("unknown line kind '" + std::string(kind) +
                  "' (expected N:, I:, P:, R:, E:, D: or #)");
    }
  }
  if (!haveDescriptor) return Error{sourceName + ": no R: descriptor line"};
  return rec;
}

Expected<HidRecording> loadHidRecording(const std::filesystem::path& path) {
  Expected<std::string> text = readFile(path);
  if (!text) return text.error();
  return parseHidRecording(*text, path.string());
}

std::string formatEventLine(const HidEvent& event) {
  char ts[40];
  std::snprintf(ts, sizeof ts, "%06llu.%06llu", (unsigned long long)(event.microseconds / 1000000),
                (unsigned long long)(event.microseconds % 1000000));
  return std::string("E: ") + ts + " " + hexBytes(event.bytes) + "\n";
}

std::string serializeHidRecording(const HidRecording& recording,
                                  const std::vector<std::string>& header) {
  std::string s;
  for (const std::string& h : header) s += "# " + h + "\n";
  s += "N: " + recording.name + "\n";
  if (!recording.phys.empty()) s += "P: " + recording.phys + "\n";
  char id[64];
  std::snprintf(id, sizeof id, "I: %x %04x %04x\n", recording.bus, recording.vendor,
                recording.product);
  s += id;
  s += "R: " + hexBytes(recording.descriptor) + "\n";
  for (const HidEvent& e : recording.events) s += formatEventLine(e);
  return s;
}

}  // namespace mimic::hid
