#include "mimic/viewer/recent_files.h"

#include <algorithm>
#include <cassert>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "mimic/util/atomic_file.h"

namespace mimic {

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

constexpr const char* kFormat = "mimic-recent-files";
constexpr int kVersion = 1;

Expected<fs::path> xdgDirectory(const char* variable, const fs::path& fallback) {
  // The XDG spec: a relative value is invalid and must be ignored.
  if (const char* v = std::getenv(variable); v && *v && fs::path(v).is_absolute())
    return fs::path(v) / "mimic";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / fallback / "mimic";
  return Error{std::string("neither ") + variable +
               " nor HOME is set: no folder for the viewer's files"};
}

fs::path normalised(const fs::path& p) {
  std::error_code ec;
  const fs::path a = fs::absolute(p, ec);
  return (ec ? p : a).lexically_normal();
}

}  // namespace

Expected<fs::path> userConfigDirectory() {
  return xdgDirectory("XDG_CONFIG_HOME", ".config");
}

Expected<fs::path> userStateDirectory() {
  return xdgDirectory("XDG_STATE_HOME", fs::path(".local") / "state");
}

RecentFiles::RecentFiles(size_t capacity) : capacity_(capacity) {
  assert(capacity > 0);
}

RecentFiles RecentFiles::load(const fs::path& file, std::string* warning, size_t capacity) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return RecentFiles(capacity);
  Expected<std::string> text = readFile(file);
  Expected<RecentFiles> r =
      text ? parse(*text, file.string(), capacity) : Expected<RecentFiles>(text.error());
  if (r) return std::move(*r);
  if (warning) *warning = r.error().message + " (the recent files list starts empty)";
  return RecentFiles(capacity);
}

Expected<RecentFiles> RecentFiles::parse(const std::string& text, const std::string& sourceName,
                                         size_t capacity) {
  const Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded()) return Error{sourceName + ": not valid JSON"};
  if (!j.is_object()) return Error{sourceName + ": must be a JSON object"};
  if (!j.contains("format") || j["format"] != kFormat)
    return Error{sourceName + ": /format: must be \"" + kFormat + "\""};
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"] != kVersion)
    return Error{sourceName + ": /version: must be " + std::to_string(kVersion)};
  if (!j.contains("files") || !j["files"].is_array())
    return Error{sourceName + ": /files: must be an array of paths"};
  RecentFiles r(capacity);
  const Json& files = j["files"];
  for (size_t i = files.size(); i-- > 0;) {
    if (!files[i].is_string() || files[i].get<std::string>().empty())
      return Error{sourceName + ": /files/" + std::to_string(i) + ": must be a non-empty string"};
    r.add(files[i].get<std::string>());  // oldest first, so the first ends up first
  }
  return r;
}

std::string RecentFiles::serialize() const {
  Json files = Json::array();
  for (const fs::path& f : files_) files.push_back(f.string());
  const Json j = {{"format", kFormat}, {"version", kVersion}, {"files", std::move(files)}};
  return j.dump(2) + "\n";
}

Status RecentFiles::save(const fs::path& file) const {
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) return Error{file.parent_path().string() + ": cannot create the folder: " + ec.message()};
  return writeFileAtomically(file, serialize());
}

void RecentFiles::add(const fs::path& path) {
  const fs::path p = normalised(path);
  remove(p);
  files_.insert(files_.begin(), p);
  if (files_.size() > capacity_) files_.resize(capacity_);
}

void RecentFiles::remove(const fs::path& path) {
  const fs::path p = normalised(path);
  files_.erase(std::remove(files_.begin(), files_.end(), p), files_.end());
}

size_t RecentFiles::removeMissing() {
  const size_t before = files_.size();
  files_.erase(std::remove_if(files_.begin(), files_.end(),
                              [](const fs::path& p) {
                                std::error_code ec;
                                return !fs::exists(p, ec);
                              }),
               files_.end());
  return before - files_.size();
}

}  // namespace mimic
