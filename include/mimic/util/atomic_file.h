#pragma once
// Atomic file writes: the user's file is either the old one or the complete new one, never a
// truncated mix. Data goes to a temporary file beside the target, is flushed, then renamed over
// the target (rename(2) is atomic within one file system).

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

#include "mimic/util/expected.h"

namespace mimic {

// Writes `bytes` to `path` atomically. Errors name the path.
Status writeFileAtomically(const std::filesystem::path& path, const std::string& bytes);

// Calls `write(tempPath)` so that a library that insists on writing a file by name (tinygltf,
// OpenMesh, OpenEXR) still lands atomically; the temporary file keeps the target's extension.
// `write` returns false or an error to abort; the target is then left untouched.
Status writeFileAtomicallyWith(const std::filesystem::path& path,
                               const std::function<Status(const std::filesystem::path&)>& write);

// Reads a whole file. Errors name the path.
Expected<std::string> readFile(const std::filesystem::path& path);

}  // namespace mimic
