#pragma once
// The `--size WIDTHxHEIGHT` argument of the commands that render.

#include <optional>
#include <regex>
#include <string>
#include <utility>

namespace mimic::app {

// "1280x720" -> {1280, 720}; empty on anything else or outside 1..16384.
inline std::optional<std::pair<int, int>> parseImageSize(const std::string& text) {
  static const std::regex pattern("([0-9]{1,5})[xX]([0-9]{1,5})");
  std::smatch m;
  if (!std::regex_match(text, m, pattern)) return std::nullopt;
  const int w = std::stoi(m[1]), h = std::stoi(m[2]);
  if (w < 1 || h < 1 || w > 16384 || h > 16384) return std::nullopt;
  return std::pair{w, h};
}

}  // namespace mimic::app
