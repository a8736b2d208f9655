// libFuzzer target for parseOutputPattern (anim/output_pattern.h), the `mimic render --out`
// argument. Every input must give an error or a pattern whose files keep the extension, lose
// every '#', and differ for different frames.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "mimic/anim/output_pattern.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mimic::Expected<mimic::OutputPattern> p = mimic::parseOutputPattern(text);
  if (!p) {
    if (p.error().message.empty()) std::abort();
    return 0;
  }
  const int frames[] = {-10000000, -7, 0, 1, 99, 100, 12345, 10000000};
  for (int f : frames) {
    const std::string path = p->path(f).string();
    if (p->frameRuns == 0) {
      if (path != text) std::abort();
      continue;
    }
    if (path.find('#') != std::string::npos) std::abort();
    if (std::filesystem::path(path).extension() != std::filesystem::path(text).extension())
      std::abort();
    for (int g : frames)
      if (g != f && p->path(g).string() == path) std::abort();
  }
  if (!p->checkFrames({1}).ok()) std::abort();
  if (p->checkFrames({1, 2}).ok() != (p->frameRuns > 0)) std::abort();
  return 0;
}
