#pragma once
// The viewer's memory between runs, kept in the user's folders (XDG base directories):
//   $XDG_CONFIG_HOME/mimic (else ~/.config/mimic)       recent.json: File > Open Recent
//   $XDG_STATE_HOME/mimic (else ~/.local/state/mimic)   autosave/: the autosaves (autosave.h)
//
// recent.json: {"format": "mimic-recent-files", "version": 1, "files": ["/abs/a.mimic", ...]},
// most recent first, absolute normalised paths, no repeats, at most `capacity` entries. It is
// written atomically (creating the folder). A file that cannot be parsed (corrupt, a newer
// format) is ignored: the list starts empty and parse() says why, for the status line; it is
// replaced on the next write. Entries whose file is gone are kept (shown greyed) until
// removeMissing().

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "mimic/util/expected.h"

namespace mimic {

// The folders above; an Error when neither the XDG variable nor HOME is set.
Expected<std::filesystem::path> userConfigDirectory();
Expected<std::filesystem::path> userStateDirectory();

class RecentFiles {
 public:
  static constexpr size_t kDefaultCapacity = 10;
  explicit RecentFiles(size_t capacity = kDefaultCapacity);

  // Reads `file`; a missing file is an empty list, a bad one an empty list and a warning.
  static RecentFiles load(const std::filesystem::path& file, std::string* warning,
                          size_t capacity = kDefaultCapacity);
  static Expected<RecentFiles> parse(const std::string& text, const std::string& sourceName,
                                     size_t capacity = kDefaultCapacity);
  std::string serialize() const;
  Status save(const std::filesystem::path& file) const;

  // Puts `path` first (absolute, normalised), dropping an older entry and the oldest beyond the
  // capacity.
  void add(const std::filesystem::path& path);
  void remove(const std::filesystem::path& path);
  // Drops entries whose file no longer exists; returns how many.
  size_t removeMissing();
  const std::vector<std::filesystem::path>& files() const { return files_; }
  size_t capacity() const { return capacity_; }

 private:
  size_t capacity_;
  std::vector<std::filesystem::path> files_;
};

}  // namespace mimic
