#include "mimic/viewer/autosave.h"

#include <cstdint>
#include <cstdio>
#include <system_error>

#include "mimic/transfer/transfer_files.h"

namespace mimic {

namespace fs = std::filesystem;

namespace {

// FNV-1a, 64 bits: stable across runs and builds (std::hash is not promised to be).
uint64_t fnv1a(const std::string& s) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

fs::path autosavePath(const fs::path& stateDirectory, const fs::path& scenePath) {
  const fs::path dir = stateDirectory / "autosave";
  if (scenePath.empty()) return dir / "untitled.mimic";
  std::error_code ec;
  fs::path absolute = fs::absolute(scenePath, ec);
  if (ec) absolute = scenePath;
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx",
                static_cast<unsigned long long>(fnv1a(absolute.lexically_normal().string())));
  return dir / (scenePath.stem().string() + "-" + hash + ".mimic");
}

bool autosaveIsNewer(const fs::path& autosave, const fs::path& scenePath) {
  std::error_code ec;
  const fs::file_time_type saved = fs::last_write_time(autosave, ec);
  if (ec) return false;
  if (scenePath.empty()) return true;
  const fs::file_time_type scene = fs::last_write_time(scenePath, ec);
  return ec || saved > scene;
}

void removeAutosave(const fs::path& autosave) {
  std::error_code ec;
  fs::remove(autosave, ec);
  for (const char* suffix : {".mask.json", ".transfer.json", ".face.ply", ".landmarks.json"})
    fs::remove(besideScene(autosave, suffix), ec);
}

}  // namespace mimic
