#include "mimic/anim/output_pattern.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <set>

namespace mimic {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// printf's "%0*d" (the sign counts toward the width), for any width: a fixed buffer would cut
// a wide run short and give every frame the same file.
std::string padded(int frame, int width) {
  const bool negative = frame < 0;
  std::string digits = std::to_string(negative ? -int64_t(frame) : int64_t(frame));
  const size_t body = size_t(std::max(0, width - (negative ? 1 : 0)));
  if (digits.size() < body) digits.insert(0, body - digits.size(), '0');
  return negative ? "-" + digits : digits;
}

Error bad(const std::string& text, const std::string& problem) {
  return Error{"output pattern '" + text + "': " + problem};
}

}  // namespace

const char* toString(ImageFormat format) {
  switch (format) {
    case ImageFormat::Png:
      return "png";
    case ImageFormat::Exr:
      return "exr";
  }
  return "?";
}

Expected<OutputPattern> parseOutputPattern(const std::string& text) {
  if (text.empty()) return bad(text, "is empty");
  if (text.back() == '/') return bad(text, "names a directory, not a file");
  const std::filesystem::path path(text);
  const std::string name = path.filename().string();
  if (name == "." || name == "..") return bad(text, "names a directory, not a file");
  const std::filesystem::path file(name);
  const std::string extension = lower(file.extension().string());
  if (file.stem().empty() || extension.empty() || extension == ".")
    return bad(text, "needs a file name ending in .png or .exr");
  if (extension.find('#') != std::string::npos)
    return bad(text, "'#' in the extension: the frame number goes before .png or .exr");

  OutputPattern p;
  p.text = text;
  if (extension == ".png")
    p.format = ImageFormat::Png;
  else if (extension == ".exr")
    p.format = ImageFormat::Exr;
  else
    return bad(text,
               "unknown image format '" + file.extension().string() + "' (give .png or .exr)");
  for (size_t i = 0; i < text.size();) {
    if (text[i] != '#') {
      ++i;
      continue;
    }
    const size_t run = text.find_first_not_of('#', i);
    const int width = int((run == std::string::npos ? text.size() : run) - i);
    p.minWidth = p.frameRuns == 0 ? width : std::min(p.minWidth, width);
    ++p.frameRuns;
    i += size_t(width);
  }
  return p;
}

std::filesystem::path OutputPattern::path(int frame) const {
  if (frameRuns == 0) return text;
  std::string out;
  for (size_t i = 0; i < text.size();) {
    if (text[i] != '#') {
      out += text[i++];
      continue;
    }
    size_t run = text.find_first_not_of('#', i);
    if (run == std::string::npos) run = text.size();
    out += padded(frame, int(run - i));
    i = run;
  }
  return out;
}

Status OutputPattern::checkFrames(const std::vector<int>& frames) const {
  if (frameRuns > 0) return {};
  const std::set<int> distinct(frames.begin(), frames.end());
  if (distinct.size() > 1)
    return bad(text, "has no '#' for the frame number, but " + std::to_string(distinct.size()) +
                         " frames were asked for (write e.g. face_####" +
                         std::filesystem::path(text).extension().string() + ")");
  return {};
}

}  // namespace mimic
