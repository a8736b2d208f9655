#include "mimic/util/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

namespace mimic {
namespace fs = std::filesystem;

namespace {

fs::path temporarySibling(const fs::path& path) {
  std::random_device rd;
  std::ostringstream name;
  name << '.' << path.stem().string() << ".tmp" << std::hex << rd() << path.extension().string();
  return path.parent_path() / name.str();
}

Status errnoError(const fs::path& path, const char* what) {
  return Error{path.string() + ": " + what + ": " + std::strerror(errno)};
}

// fsync so that a crash after the rename cannot leave an empty file behind the new name.
Status syncFile(const fs::path& path) {
  FILE* f = std::fopen(path.c_str(), "rb+");
  if (!f) return errnoError(path, "cannot reopen temporary file");
  const int rc = ::fsync(fileno(f));
  std::fclose(f);
  if (rc != 0) return errnoError(path, "cannot flush");
  return {};
}

}  // namespace

Status writeFileAtomicallyWith(const fs::path& path,
                               const std::function<Status(const fs::path&)>& write) {
  std::error_code ec;
  const fs::path parent = path.parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    return Error{path.string() + ": directory " + parent.string() + " does not exist"};
  const fs::path tmp = temporarySibling(path);
  Status st = write(tmp);
  if (st.ok()) st = syncFile(tmp);
  if (st.ok() && std::rename(tmp.c_str(), path.c_str()) != 0)
    st = errnoError(path, "cannot rename");
  if (!st.ok()) fs::remove(tmp, ec);
  return st;
}

Status writeFileAtomically(const fs::path& path, const std::string& bytes) {
  return writeFileAtomicallyWith(path, [&](const fs::path& tmp) -> Status {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return errnoError(tmp, "cannot create");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) return errnoError(tmp, "cannot write");
    return {};
  });
}

Expected<std::string> readFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Error{path.string() + ": no such file"};
  if (fs::is_directory(path, ec)) return Error{path.string() + ": is a directory, not a file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open: " + std::strerror(errno)};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Error{path.string() + ": read error"};
  return ss.str();
}

}  // namespace mimic
