// Mimic's strict parse of OBJ, OFF, PLY and STL ahead of OpenMesh. OpenMesh's readers trust
// their input: they loop on declared counts, read out-of-range handles, misparse comments,
// colours and wrapped lines, and silently drop faces. Each function here checks the whole file
// and returns the same numbers in the one layout OpenMesh reads correctly.

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <vector>

#include "mesh_io_detail.h"

namespace mimic::detail {
namespace {

constexpr long long kMaxCount = 2147483647;  // OpenMesh stores counts and indices in int

std::string lineError(size_t line, const std::string& what) {
  return "line " + std::to_string(line) + ": " + what;
}

std::string shown(std::string_view token) {
  constexpr size_t kMax = 32;
  std::string s(token.substr(0, kMax));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return "'" + s + (token.size() > kMax ? "...'" : "'");
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Lines split on '\n' (a trailing '\r' is whitespace), numbered from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view data) : data_(data) {}
  bool next(std::string_view* line) {
    if (pos_ >= data_.size()) return false;
    size_t end = data_.find('\n', pos_);
    if (end == std::string_view::npos) end = data_.size();
    *line = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  size_t number() const { return number_; }
  size_t offset() const { return std::min(pos_, data_.size()); }

 private:
  std::string_view data_;
  size_t pos_ = 0;
  size_t number_ = 0;
};

void splitTokens(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

// Whitespace-separated tokens across lines (PLY's ASCII body), tracking the line number.
class TokenCursor {
 public:
  TokenCursor(std::string_view data, size_t firstLine) : data_(data), line_(firstLine) {}
  bool next(std::string_view* token) {
    while (pos_ < data_.size() && (isSpace(data_[pos_]) || data_[pos_] == '\n')) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= data_.size()) return false;
    const size_t start = pos_;
    while (pos_ < data_.size() && !isSpace(data_[pos_]) && data_[pos_] != '\n') ++pos_;
    *token = data_.substr(start, pos_ - start);
    return true;
  }
  size_t line() const { return line_; }

 private:
  std::string_view data_;
  size_t pos_ = 0;
  size_t line_;
};

// Checks a coordinate-like token; `what` names it ("vertex 3").
Status checkFloat(std::string_view token, size_t line, const std::string& what) {
  float v;
  switch (parseFloatToken(token, &v)) {
    case NumberError::None:
      return {};
    case NumberError::NonFinite:
      return Error{lineError(line, what +
                                       " has a non-finite (NaN, infinite or out of float "
                                       "range) coordinate " +
                                       shown(token))};
    case NumberError::Syntax:
      break;
  }
  return Error{lineError(line, what + ": " + shown(token) + " is not a number")};
}

// A token checkFloat accepted.
float floatValue(std::string_view token) {
  float v = 0.0f;
  parseFloatToken(token, &v);
  return v;
}

glm::vec3 vec3Value(const std::vector<std::string_view>& tokens, size_t first) {
  return {floatValue(tokens[first]), floatValue(tokens[first + 1]), floatValue(tokens[first + 2])};
}

void hashCorners(uint64_t* hash, const std::vector<long long>& corners) {
  std::vector<uint32_t> c(corners.begin(), corners.end());
  hashPolygon(hash, c.data(), c.size());
}

// Repeated entries in one polygon; sorting a copy keeps huge polygons linear-logarithmic.
bool hasDuplicate(std::vector<long long> values, long long* repeated) {
  std::sort(values.begin(), values.end());
  for (size_t i = 1; i < values.size(); ++i)
    if (values[i] == values[i - 1]) {
      *repeated = values[i];
      return true;
    }
  return false;
}

void appendJoined(std::string* out, const std::vector<std::string_view>& tokens, size_t first,
                  size_t last) {
  for (size_t k = first; k < last; ++k) {
    if (k > first) out->push_back(' ');
    out->append(tokens[k]);
  }
  out->push_back('\n');
}

// ----------------------------------------------------------------------------------- OBJ

struct ObjIndexCheck {
  long long maxIndex = 0;  // largest positive (1-based) index seen
  size_t line = 0;
};

// Resolves one OBJ index (1-based, or negative = relative to the elements read so far).
Status resolveObjIndex(std::string_view token, size_t countSoFar, const char* kind, size_t line,
                       ObjIndexCheck* check, long long* absolute) {
  long long v = 0;
  if (!parseIntToken(token, &v) || v > kMaxCount || v < -kMaxCount)
    return Error{lineError(line, std::string("face has a bad ") + kind + " index " + shown(token))};
  if (v == 0)
    return Error{
        lineError(line, std::string("face uses ") + kind + " index 0 (OBJ indices start at 1)")};
  if (v < 0) {
    if (static_cast<long long>(countSoFar) + v < 0)
      return Error{lineError(line, std::string("face uses relative ") + kind + " index " +
                                       std::to_string(v) + " but only " +
                                       std::to_string(countSoFar) + " precede it")};
    *absolute = static_cast<long long>(countSoFar) + v;
    return {};
  }
  if (v > check->maxIndex) {
    check->maxIndex = v;
    check->line = line;
  }
  *absolute = v - 1;
  return {};
}

Status checkObjRange(const ObjIndexCheck& check, size_t count, const char* kind) {
  if (check.maxIndex <= static_cast<long long>(count)) return {};
  return Error{lineError(check.line, std::string("face uses ") + kind + " " +
                                         std::to_string(check.maxIndex) + ", but the file has " +
                                         std::to_string(count) + " " + kind + "s (index out " +
                                         "of range)")};
}

}  // namespace

Expected<PreparedMesh> prepareObj(std::string_view bytes) {
  PreparedMesh out;
  out.bytes.reserve(bytes.size());
  size_t nv = 0, nvt = 0, nvn = 0, nf = 0;
  ObjIndexCheck vCheck, tCheck, nCheck;
  std::vector<std::string_view> tokens, parts;
  std::vector<long long> corners;
  size_t triangles = 0;
  std::vector<std::pair<size_t, std::string>> materialRuns;  // first triangle, usemtl name
  LineReader lines(bytes);
  std::string_view line;
  while (lines.next(&line)) {
    const size_t ln = lines.number();
    splitTokens(line, &tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    if (tokens.back().back() == '\\')
      return Error{lineError(ln, "line continuation ('\\') is not supported")};
    const std::string_view kw = tokens[0];
    if (kw == "v" || kw == "vn") {
      const bool isNormal = kw == "vn";
      const std::string what =
          (isNormal ? "normal " : "vertex ") + std::to_string(isNormal ? nvn + 1 : nv + 1);
      if (tokens.size() < 4) return Error{lineError(ln, what + " needs x, y and z")};
      for (size_t k = 1; k <= 3; ++k)
        if (Status st = checkFloat(tokens[k], ln, what); !st.ok()) return st.error();
      appendJoined(&out.bytes, tokens, 0, 4);
      if (!isNormal) out.positions.push_back(vec3Value(tokens, 1));
      (isNormal ? nvn : nv)++;
    } else if (kw == "vt") {
      const std::string what = "texture coordinate " + std::to_string(nvt + 1);
      if (tokens.size() < 2) return Error{lineError(ln, what + " has no value")};
      for (size_t k = 1; k < std::min<size_t>(tokens.size(), 3); ++k)
        if (Status st = checkFloat(tokens[k], ln, what); !st.ok()) return st.error();
      // OpenMesh rejects the 1D form "vt u"; v defaults to 0 in the OBJ specification.
      out.bytes.append("vt ").append(tokens[1]).append(" ");
      out.bytes.append(tokens.size() >= 3 ? tokens[2] : std::string_view("0")).append("\n");
      ++nvt;
    } else if (kw == "f") {
      const std::string what = "face " + std::to_string(nf + 1);
      if (tokens.size() < 4)
        return Error{lineError(ln, what + " has " + std::to_string(tokens.size() - 1) +
                                       " corners; at least 3 are needed")};
      corners.clear();
      for (size_t k = 1; k < tokens.size(); ++k) {
        const std::string_view corner = tokens[k];
        parts.clear();
        size_t start = 0;
        for (size_t slash; (slash = corner.find('/', start)) != std::string_view::npos;) {
          parts.push_back(corner.substr(start, slash - start));
          start = slash + 1;
        }
        parts.push_back(corner.substr(start));
        // v, v/t, v/t/n or v//n.
        const bool ok = parts.size() <= 3 && !parts[0].empty() &&
                        (parts.size() != 2 || !parts[1].empty()) &&
                        (parts.size() != 3 || !parts[2].empty());
        if (!ok) return Error{lineError(ln, what + " has a malformed corner " + shown(corner))};
        long long v = 0, ignored = 0;
        if (Status st = resolveObjIndex(parts[0], nv, "vertex", ln, &vCheck, &v); !st.ok())
          return st.error();
        corners.push_back(v);
        if (parts.size() >= 2 && !parts[1].empty())
          if (Status st =
                  resolveObjIndex(parts[1], nvt, "texture coordinate", ln, &tCheck, &ignored);
              !st.ok())
            return st.error();
        if (parts.size() == 3)
          if (Status st = resolveObjIndex(parts[2], nvn, "normal", ln, &nCheck, &ignored); !st.ok())
            return st.error();
      }
      long long repeated = 0;
      if (hasDuplicate(corners, &repeated))
        return Error{
            lineError(ln, what + " uses vertex " + std::to_string(repeated + 1) + " twice")};
      appendJoined(&out.bytes, tokens, 0, tokens.size());
      hashCorners(&out.polygonHash, corners);
      ++nf;
      triangles += corners.size() - 2;  // as toTriMesh fans the polygon
    } else if (kw == "usemtl") {
      // The name is the rest of the line: names with spaces exist in the wild.
      std::string name;
      for (size_t k = 1; k < tokens.size(); ++k) name.append(k > 1 ? " " : "").append(tokens[k]);
      if (materialRuns.empty() && triangles > 0) materialRuns.push_back({0, ""});
      if (materialRuns.empty() || materialRuns.back().second != name)
        materialRuns.push_back({triangles, std::move(name)});
    }
    // Groups, smoothing, material libraries, lines, points and free-form geometry carry
    // nothing a TriMesh holds; mtllib in particular would make OpenMesh open files.
  }
  if (Status st = checkObjRange(vCheck, nv, "vertex"); !st.ok()) return st.error();
  if (Status st = checkObjRange(tCheck, nvt, "texture coordinate"); !st.ok()) return st.error();
  if (Status st = checkObjRange(nCheck, nvn, "normal"); !st.ok()) return st.error();
  if (nf == 0)
    return Error{"contains no faces (" + std::to_string(nv) + " vertices); a mesh needs at " +
                 "least one 'f' line"};
  out.vertexCount = nv;
  out.faceCount = nf;
  for (size_t r = 0; r < materialRuns.size(); ++r) {
    const size_t end = r + 1 < materialRuns.size() ? materialRuns[r + 1].first : triangles;
    out.parts.push_back({end - materialRuns[r].first, MeshMaterial{materialRuns[r].second}});
  }
  return out;
}

// ----------------------------------------------------------------------------------- OFF

namespace {

// Next line with content once '#' comments are cut off.
bool nextOffLine(LineReader* lines, std::vector<std::string_view>* tokens) {
  std::string_view line;
  while (lines->next(&line)) {
    const size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    splitTokens(line, tokens);
    if (!tokens->empty()) return true;
  }
  return false;
}

}  // namespace

Expected<PreparedMesh> prepareOff(std::string_view bytes) {
  LineReader lines(bytes);
  std::vector<std::string_view> tokens;
  if (!nextOffLine(&lines, &tokens)) return Error{"contains no OFF header"};
  std::string_view kw = tokens[0];
  const std::string_view original = kw;
  const bool hasTex = kw.substr(0, 2) == "ST";
  if (hasTex) kw.remove_prefix(2);
  const bool hasColor = !kw.empty() && kw[0] == 'C';
  if (hasColor) kw.remove_prefix(1);
  const bool hasNormal = !kw.empty() && kw[0] == 'N';
  if (hasNormal) kw.remove_prefix(1);
  if (!kw.empty() && (kw[0] == '4' || kw[0] == 'n'))
    return Error{lineError(
        lines.number(), "OFF variant " + shown(original) + " (not 3D vertices) is not supported")};
  if (kw != "OFF")
    return Error{lineError(lines.number(), "not an OFF file: it starts with " + shown(original) +
                                               " instead of [ST][C][N]OFF")};
  std::vector<std::string_view> counts(tokens.begin() + 1, tokens.end());
  if (!counts.empty() && counts[0] == "BINARY")
    return Error{lineError(lines.number(), "binary OFF is not supported")};
  if (counts.empty()) {
    if (!nextOffLine(&lines, &tokens)) return Error{"truncated: the OFF header has no counts"};
    counts = tokens;
  }
  long long nv = 0, nf = 0, ne = 0;
  if (counts.size() < 2 || counts.size() > 3 || !parseIntToken(counts[0], &nv) ||
      !parseIntToken(counts[1], &nf) || (counts.size() == 3 && !parseIntToken(counts[2], &ne)) ||
      nv < 0 || nf < 0 || nv > kMaxCount || nf > kMaxCount)
    return Error{lineError(lines.number(),
                           "expected the counts 'vertices faces [edges]' as "
                           "non-negative integers")};
  if (nf == 0) return Error{"contains no faces (the header declares 0)"};

  PreparedMesh out;
  out.bytes.reserve(bytes.size());
  out.bytes.append(hasTex ? "ST" : "").append(hasNormal ? "N" : "").append("OFF\n");
  out.bytes.append(std::to_string(nv) + " " + std::to_string(nf) + " 0\n");

  const size_t base = 3 + (hasNormal ? 3 : 0) + (hasTex ? 2 : 0);
  for (long long i = 0; i < nv; ++i) {
    const std::string what = "vertex " + std::to_string(i);
    if (!nextOffLine(&lines, &tokens))
      return Error{"truncated: the header declares " + std::to_string(nv) +
                   " vertices but the file ends after " + std::to_string(i)};
    const size_t colors = tokens.size() >= base ? tokens.size() - base : 99;
    const bool colorsOk = colors == 0 || (hasColor && (colors == 1 || colors == 3 || colors == 4));
    if (!colorsOk)
      return Error{
          lineError(lines.number(), what + " has " + std::to_string(tokens.size()) + " values; " +
                                        shown(original) + " needs " + std::to_string(base) +
                                        (hasColor ? " plus 0, 1, 3 or 4 colour values" : ""))};
    for (size_t k = 0; k < tokens.size(); ++k)
      if (Status st = checkFloat(tokens[k], lines.number(), what); !st.ok()) return st.error();
    // Position and normal, then (after any colour) the texture coordinate.
    appendJoined(&out.bytes, tokens, 0, 3 + (hasNormal ? 3 : 0));
    out.positions.push_back(vec3Value(tokens, 0));
    if (hasTex) {
      out.bytes.back() = ' ';
      appendJoined(&out.bytes, tokens, tokens.size() - 2, tokens.size());
    }
  }
  std::vector<long long> corners;
  for (long long f = 0; f < nf; ++f) {
    const std::string what = "face " + std::to_string(f);
    if (!nextOffLine(&lines, &tokens))
      return Error{"truncated: the header declares " + std::to_string(nf) +
                   " faces but the file ends after " + std::to_string(f)};
    const size_t ln = lines.number();
    long long n = 0;
    if (!parseIntToken(tokens[0], &n) || n < 3)
      return Error{lineError(
          ln, what + " must start with its corner count (3 or more), not " + shown(tokens[0]))};
    if (static_cast<long long>(tokens.size()) - 1 < n)
      return Error{lineError(ln, std::string(lines.offset() == bytes.size() ? "truncated: " : "") +
                                     what + " declares " + std::to_string(n) +
                                     " corners but lists " + std::to_string(tokens.size() - 1) +
                                     " values")};
    const size_t extra = tokens.size() - 1 - static_cast<size_t>(n);
    if (extra != 0 && extra != 1 && extra != 3 && extra != 4)
      return Error{lineError(ln, what + " has " + std::to_string(extra) +
                                     " values after its corners (a colour has 1, 3 or 4)")};
    corners.clear();
    for (long long k = 1; k <= n; ++k) {
      long long idx = 0;
      if (!parseIntToken(tokens[k], &idx))
        return Error{lineError(ln, what + " has a bad vertex index " + shown(tokens[k]))};
      if (idx < 0 || idx >= nv)
        return Error{lineError(ln, what + " uses vertex " + std::to_string(idx) +
                                       ", but there are only " + std::to_string(nv) +
                                       " vertices (index out of range)")};
      corners.push_back(idx);
    }
    for (size_t k = 1 + static_cast<size_t>(n); k < tokens.size(); ++k)
      if (Status st = checkFloat(tokens[k], ln, what + " colour"); !st.ok()) return st.error();
    long long repeated = 0;
    if (hasDuplicate(corners, &repeated))
      return Error{lineError(ln, what + " uses vertex " + std::to_string(repeated) + " twice")};
    appendJoined(&out.bytes, tokens, 0, 1 + static_cast<size_t>(n));
    hashCorners(&out.polygonHash, corners);
  }
  if (nextOffLine(&lines, &tokens))
    return Error{lineError(lines.number(), "unexpected data after the last of the " +
                                               std::to_string(nf) + " declared faces")};
  out.vertexCount = static_cast<size_t>(nv);
  out.faceCount = static_cast<size_t>(nf);
  return out;
}

// ----------------------------------------------------------------------------------- PLY

namespace {

struct PlyType {
  const char* name;
  int size;
  bool isFloat;
  bool isSigned;
};

constexpr PlyType kPlyTypes[] = {
    {"char", 1, false, true},    {"int8", 1, false, true},    {"uchar", 1, false, false},
    {"uint8", 1, false, false},  {"short", 2, false, true},   {"int16", 2, false, true},
    {"ushort", 2, false, false}, {"uint16", 2, false, false}, {"int", 4, false, true},
    {"int32", 4, false, true},   {"uint", 4, false, false},   {"uint32", 4, false, false},
    {"float", 4, true, true},    {"float32", 4, true, true},  {"double", 8, true, true},
    {"float64", 8, true, true},
};

const PlyType* findPlyType(std::string_view name) {
  for (const PlyType& t : kPlyTypes)
    if (name == t.name) return &t;
  return nullptr;
}

// The list-count type OpenMesh 9 parses with the same value for every count Mimic accepts
// (non-negative, below 2^31): it only knows uchar, uint8, uint16 and int.
const char* openMeshCountType(const PlyType* t) {
  return t->size == 1 ? "uchar" : t->size == 2 ? "uint16" : "int";
}

enum class PlyRole { Other, X, Y, Z, NX, NY, NZ, U, V, Indices };

struct PlyProperty {
  std::string name;
  const PlyType* type = nullptr;
  const PlyType* countType = nullptr;  // lists only
  PlyRole role = PlyRole::Other;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  size_t line = 0;
  std::vector<PlyProperty> props;
};

enum class PlyEncoding { Ascii, LittleEndian, BigEndian };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;  // up to and including "face"
  size_t vertexElement = 0, faceElement = 0;
  size_t bodyOffset = 0;
  size_t bodyLine = 0;
};

PlyRole vertexRole(std::string_view name) {
  if (name == "x") return PlyRole::X;
  if (name == "y") return PlyRole::Y;
  if (name == "z") return PlyRole::Z;
  if (name == "nx") return PlyRole::NX;
  if (name == "ny") return PlyRole::NY;
  if (name == "nz") return PlyRole::NZ;
  if (name == "u" || name == "s" || name == "texture_u") return PlyRole::U;
  if (name == "v" || name == "t" || name == "texture_v") return PlyRole::V;
  return PlyRole::Other;
}

const char* roleName(PlyRole role) {
  switch (role) {
    case PlyRole::X:
      return "x";
    case PlyRole::Y:
      return "y";
    case PlyRole::Z:
      return "z";
    case PlyRole::NX:
      return "nx";
    case PlyRole::NY:
      return "ny";
    case PlyRole::NZ:
      return "nz";
    case PlyRole::U:
      return "u";
    case PlyRole::V:
      return "v";
    case PlyRole::Indices:
      return "vertex_indices";
    case PlyRole::Other:
      break;
  }
  return "";
}

Status checkVertexRoles(const PlyElement& e, PlyEncoding encoding) {
  int seen[10] = {};
  for (const PlyProperty& p : e.props) {
    if (p.role == PlyRole::Other) continue;
    if (++seen[int(p.role)] > 1)
      return Error{lineError(e.line, "element 'vertex' has two properties for '" +
                                         std::string(roleName(p.role)) + "'")};
    // OpenMesh's binary reader converts only float and double into coordinates.
    if (encoding != PlyEncoding::Ascii && !p.type->isFloat)
      return Error{lineError(e.line, "vertex property '" + p.name + "' has type " + p.type->name +
                                         "; binary PLY needs float or double")};
  }
  auto count = [&](PlyRole r) { return seen[int(r)]; };
  if (!count(PlyRole::X) || !count(PlyRole::Y) || !count(PlyRole::Z))
    return Error{lineError(e.line, "element 'vertex' lacks one of the properties x, y, z")};
  const int normals = count(PlyRole::NX) + count(PlyRole::NY) + count(PlyRole::NZ);
  if (normals != 0 && normals != 3)
    return Error{lineError(e.line, "element 'vertex' has some but not all of nx, ny, nz")};
  if (count(PlyRole::U) != count(PlyRole::V))
    return Error{lineError(e.line, "element 'vertex' has only one texture coordinate (u or v)")};
  return {};
}

Expected<PlyHeader> parsePlyHeader(std::string_view bytes) {
  PlyHeader h;
  LineReader lines(bytes);
  std::string_view line;
  std::vector<std::string_view> t;
  if (!lines.next(&line) || (splitTokens(line, &t), t.size() != 1 || t[0] != "ply"))
    return Error{"not a PLY file: the first line is not 'ply'"};
  bool haveFormat = false, ended = false;
  std::vector<PlyElement> all;
  while (lines.next(&line)) {
    const size_t ln = lines.number();
    splitTokens(line, &t);
    if (t.empty()) continue;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") {
      ended = true;
      break;
    }
    if (t[0] == "format") {
      if (haveFormat || !all.empty())
        return Error{lineError(ln, "'format' must appear once, before the elements")};
      if (t.size() != 3 || (t[2] != "1.0" && t[2] != "1"))
        return Error{lineError(ln,
                               "expected 'format <ascii|binary_little_endian|"
                               "binary_big_endian> 1.0'")};
      if (t[1] == "ascii")
        h.encoding = PlyEncoding::Ascii;
      else if (t[1] == "binary_little_endian")
        h.encoding = PlyEncoding::LittleEndian;
      else if (t[1] == "binary_big_endian")
        h.encoding = PlyEncoding::BigEndian;
      else
        return Error{lineError(ln, "unknown PLY format " + shown(t[1]))};
      haveFormat = true;
    } else if (t[0] == "element") {
      long long count = 0;
      if (!haveFormat) return Error{lineError(ln, "'element' before 'format'")};
      if (t.size() != 3 || !parseIntToken(t[2], &count) || count < 0 || count > kMaxCount)
        return Error{lineError(ln, "expected 'element <name> <count>' with a count below 2^31")};
      for (const PlyElement& e : all)
        if (e.name == t[1])
          return Error{lineError(ln, "element " + shown(t[1]) + " appears twice")};
      PlyElement e;
      e.name = std::string(t[1]);
      e.count = count;
      e.line = ln;
      all.push_back(std::move(e));
    } else if (t[0] == "property") {
      if (all.empty()) return Error{lineError(ln, "'property' before any 'element'")};
      PlyElement& e = all.back();
      PlyProperty p;
      const bool list = t.size() >= 2 && t[1] == "list";
      if (list ? t.size() != 5 : t.size() != 3)
        return Error{lineError(ln,
                               "expected 'property <type> <name>' or 'property list "
                               "<count type> <type> <name>'")};
      p.countType = list ? findPlyType(t[2]) : nullptr;
      p.type = findPlyType(t[list ? 3 : 1]);
      p.name = std::string(t[list ? 4 : 2]);
      if (!p.type || (list && (!p.countType || p.countType->isFloat)))
        return Error{lineError(ln, "unknown or unusable PLY type in property " + shown(p.name))};
      const bool isFace = e.name == "face";
      if (list && isFace && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (p.type->isFloat)
          return Error{lineError(ln, "face vertex indices must have an integer type")};
        p.role = PlyRole::Indices;
      } else if (!list && e.name == "vertex") {
        p.role = vertexRole(p.name);
        for (const PlyProperty& q : e.props)
          if (q.role == p.role && p.role != PlyRole::Other) p.role = PlyRole::Other;
      }
      for (const PlyProperty& q : e.props)
        if (q.name == p.name)
          return Error{lineError(ln, "property " + shown(p.name) + " appears twice")};
      e.props.push_back(std::move(p));
    } else {
      return Error{lineError(ln, "unknown PLY header keyword " + shown(t[0]))};
    }
  }
  if (!ended) return Error{"truncated PLY header: no 'end_header' line"};
  if (!haveFormat) return Error{"PLY header has no 'format' line"};
  h.bodyOffset = lines.offset();
  h.bodyLine = lines.number() + 1;

  bool haveVertex = false, haveFace = false;
  for (const PlyElement& e : all) {
    if (e.count > 0 && e.props.empty())
      return Error{lineError(e.line, "element " + shown(e.name) + " has no properties")};
    if (e.name == "vertex") {
      if (Status st = checkVertexRoles(e, h.encoding); !st.ok()) return st.error();
      h.vertexElement = h.elements.size();
      haveVertex = true;
    } else if (e.name == "face") {
      if (!haveVertex)
        return Error{lineError(e.line, "element 'face' comes before element 'vertex'")};
      const auto indices = std::count_if(e.props.begin(), e.props.end(), [](const PlyProperty& p) {
        return p.role == PlyRole::Indices;
      });
      if (indices != 1)
        return Error{lineError(e.line, "element 'face' needs one 'vertex_indices' list")};
      h.faceElement = h.elements.size();
      haveFace = true;
    }
    h.elements.push_back(e);
    if (haveFace) break;  // OpenMesh stops after the faces; so does Mimic
  }
  if (!haveVertex) return Error{"PLY header declares no 'vertex' element"};
  if (!haveFace) return Error{"PLY header declares no 'face' element, so there are no faces"};
  if (h.elements[h.faceElement].count == 0) return Error{"contains no faces (element 'face' 0)"};
  return h;
}

// The header OpenMesh reads: only the vertex and face elements and only the properties Mimic
// uses, one spelling per type and OpenMesh-known list count types. Everything else is cut
// from the body too, so OpenMesh never takes its paths for colours and custom properties
// (which misread double colours, and drop face properties listed before vertex_indices).
std::string canonicalPlyHeader(const PlyHeader& h) {
  std::string s = "ply\nformat ";
  s += h.encoding == PlyEncoding::Ascii          ? "ascii"
       : h.encoding == PlyEncoding::LittleEndian ? "binary_little_endian"
                                                 : "binary_big_endian";
  s += " 1.0\n";
  for (size_t ei : {h.vertexElement, h.faceElement}) {
    const PlyElement& e = h.elements[ei];
    s += "element " + e.name + " " + std::to_string(e.count) + "\n";
    for (const PlyProperty& p : e.props) {
      if (p.role == PlyRole::Other) continue;
      s += "property ";
      if (p.countType) s += std::string("list ") + openMeshCountType(p.countType) + " ";
      s += std::string(p.type->name) + " " + roleName(p.role) + "\n";
    }
  }
  return s + "end_header\n";
}

std::string truncatedPly(const PlyElement& e, long long item) {
  return "truncated: element '" + e.name + "' declares " + std::to_string(e.count) +
         " items but the data ends in item " + std::to_string(item);
}

std::string faceIndexError(long long face, long long idx, long long nv) {
  return "face " + std::to_string(face) + " uses vertex " + std::to_string(idx) +
         ", but there are only " + std::to_string(nv) + " vertices (index out of range)";
}

Status checkCorners(const std::vector<long long>& corners, long long face, size_t line) {
  long long repeated = 0;
  if (!hasDuplicate(corners, &repeated)) return {};
  const std::string what =
      "face " + std::to_string(face) + " uses vertex " + std::to_string(repeated) + " twice";
  return Error{line ? lineError(line, what) : what};
}

// Checks an ASCII body and appends the tokens of the canonical properties to out->bytes.
Status transcodePlyAscii(const PlyHeader& h, std::string_view body, PreparedMesh* out) {
  TokenCursor cursor(body, h.bodyLine);
  const long long nv = h.elements[h.vertexElement].count;
  std::string_view tok;
  std::vector<long long> corners;
  std::string& o = out->bytes;
  for (size_t ei = 0; ei <= h.faceElement; ++ei) {
    const PlyElement& e = h.elements[ei];
    const bool isVertex = ei == h.vertexElement, isFace = ei == h.faceElement;
    for (long long item = 0; item < e.count; ++item) {
      glm::vec3 position(0.0f);
      for (const PlyProperty& p : e.props) {
        if (!cursor.next(&tok)) return Error{truncatedPly(e, item)};
        const size_t ln = cursor.line();
        if (p.countType && p.role != PlyRole::Indices) {
          long long n = 0;
          if (!parseIntToken(tok, &n) || n < 0 || n > kMaxCount)
            return Error{lineError(ln, "element '" + e.name + "' item " + std::to_string(item) +
                                           " has a bad list length " + shown(tok))};
          for (long long k = 0; k < n; ++k)
            if (!cursor.next(&tok)) return Error{truncatedPly(e, item)};
        } else if (p.role == PlyRole::Indices) {
          long long n = 0;
          if (!parseIntToken(tok, &n) || n < 3 || n > kMaxCount)
            return Error{lineError(ln, "face " + std::to_string(item) + " has corner count " +
                                           shown(tok) + "; at least 3 are needed")};
          o.append(tok);
          corners.clear();
          for (long long k = 0; k < n; ++k) {
            if (!cursor.next(&tok)) return Error{truncatedPly(e, item)};
            long long idx = 0;
            if (!parseIntToken(tok, &idx))
              return Error{lineError(cursor.line(), "face " + std::to_string(item) +
                                                        " has a bad vertex index " + shown(tok))};
            if (idx < 0 || idx >= nv)
              return Error{lineError(cursor.line(), faceIndexError(item, idx, nv))};
            corners.push_back(idx);
            o.append(" ").append(tok);
          }
          if (Status st = checkCorners(corners, item, ln); !st.ok()) return st;
          hashCorners(&out->polygonHash, corners);
        } else if (isVertex && p.role != PlyRole::Other) {
          if (Status st = checkFloat(tok, ln, "vertex " + std::to_string(item)); !st.ok())
            return st;
          if (p.role == PlyRole::X || p.role == PlyRole::Y || p.role == PlyRole::Z)
            position[int(p.role) - int(PlyRole::X)] = floatValue(tok);
          o.append(tok).append(" ");
        } else {
          float f;
          long long i;
          const bool ok = p.type->isFloat ? parseFloatToken(tok, &f) != NumberError::Syntax
                                          : parseIntToken(tok, &i);
          if (!ok)
            return Error{lineError(ln, "element '" + e.name + "' item " + std::to_string(item) +
                                           ": " + shown(tok) + " is not a " + p.type->name)};
        }
      }
      if (isVertex) {
        o.back() = '\n';
        out->positions.push_back(position);
      } else if (isFace) {
        o.push_back('\n');
      }
    }
  }
  return {};
}

uint64_t readPlyBits(const unsigned char* p, int size, bool bigEndian) {
  uint64_t bits = 0;
  for (int k = 0; k < size; ++k)
    bits |= uint64_t(p[bigEndian ? k : size - 1 - k]) << (8 * (size - 1 - k));
  return bits;
}

long long readPlyInteger(const unsigned char* p, const PlyType* t, bool bigEndian) {
  const uint64_t bits = readPlyBits(p, t->size, bigEndian);
  if (!t->isSigned) return static_cast<long long>(bits);
  const int shift = 64 - 8 * t->size;
  return static_cast<long long>(bits << shift) >> shift;
}

// As OpenMesh converts: float as is, double cast to float.
float readPlyFloat(const unsigned char* p, const PlyType* t, bool bigEndian) {
  const uint64_t bits = readPlyBits(p, t->size, bigEndian);
  if (t->size == 4) {
    const uint32_t b = static_cast<uint32_t>(bits);
    float f;
    std::memcpy(&f, &b, 4);
    return f;
  }
  double d;
  std::memcpy(&d, &bits, 8);
  return static_cast<float>(d);
}

// Checks a binary body and appends the bytes of the canonical properties to out->bytes.
Status transcodePlyBinary(const PlyHeader& h, std::string_view body, PreparedMesh* out) {
  const auto* data = reinterpret_cast<const unsigned char*>(body.data());
  const size_t size = body.size();
  const bool big = h.encoding == PlyEncoding::BigEndian;
  const long long nv = h.elements[h.vertexElement].count;
  size_t pos = 0;
  std::vector<long long> corners;
  std::string& o = out->bytes;
  auto copy = [&](size_t from, size_t n) { o.append(body.data() + from, n); };
  for (size_t ei = 0; ei <= h.faceElement; ++ei) {
    const PlyElement& e = h.elements[ei];
    const bool isVertex = ei == h.vertexElement;
    size_t minItem = 0;
    for (const PlyProperty& p : e.props)
      minItem += !p.countType                 ? p.type->size
                 : p.role == PlyRole::Indices ? p.countType->size + 3 * p.type->size
                                              : p.countType->size;
    if (minItem > 0 && static_cast<unsigned long long>(e.count) > (size - pos) / minItem)
      return Error{"truncated: element '" + e.name + "' declares " + std::to_string(e.count) +
                   " items of at least " + std::to_string(minItem) + " bytes but only " +
                   std::to_string(size - pos) + " bytes remain"};
    for (long long item = 0; item < e.count; ++item) {
      glm::vec3 position(0.0f);
      for (const PlyProperty& p : e.props) {
        if (!p.countType) {
          if (size - pos < size_t(p.type->size)) return Error{truncatedPly(e, item)};
          if (isVertex && p.role != PlyRole::Other) {
            if (p.role == PlyRole::X || p.role == PlyRole::Y || p.role == PlyRole::Z)
              position[int(p.role) - int(PlyRole::X)] = readPlyFloat(data + pos, p.type, big);
            copy(pos, p.type->size);
          }
          pos += p.type->size;
          continue;
        }
        if (size - pos < size_t(p.countType->size)) return Error{truncatedPly(e, item)};
        const long long n = readPlyInteger(data + pos, p.countType, big);
        if (p.role != PlyRole::Indices) {
          if (n < 0 ||
              static_cast<unsigned long long>(n) > (size - pos - p.countType->size) / p.type->size)
            return Error{n < 0 ? "element '" + e.name + "' item " + std::to_string(item) +
                                     " has a negative list length"
                               : truncatedPly(e, item)};
          pos += p.countType->size + size_t(n) * p.type->size;
          continue;
        }
        if (n < 3)
          return Error{"face " + std::to_string(item) + " has corner count " + std::to_string(n) +
                       "; at least 3 are needed"};
        if (static_cast<unsigned long long>(n) > (size - pos - p.countType->size) / p.type->size)
          return Error{truncatedPly(e, item)};
        copy(pos, p.countType->size + size_t(n) * p.type->size);
        pos += p.countType->size;
        corners.clear();
        for (long long k = 0; k < n; ++k, pos += p.type->size) {
          const long long idx = readPlyInteger(data + pos, p.type, big);
          if (idx < 0 || idx >= nv) return Error{faceIndexError(item, idx, nv)};
          corners.push_back(idx);
        }
        if (Status st = checkCorners(corners, item, 0); !st.ok()) return st;
        hashCorners(&out->polygonHash, corners);
      }
      if (isVertex) out->positions.push_back(position);
    }
  }
  return {};
}

}  // namespace

Expected<PreparedMesh> preparePly(std::string_view bytes) {
  Expected<PlyHeader> header = parsePlyHeader(bytes);
  if (!header) return header.error();
  PreparedMesh out;
  out.bytes = canonicalPlyHeader(*header);
  const std::string_view body = bytes.substr(header->bodyOffset);
  Status st = header->encoding == PlyEncoding::Ascii ? transcodePlyAscii(*header, body, &out)
                                                     : transcodePlyBinary(*header, body, &out);
  if (!st.ok()) return st.error();
  out.binary = header->encoding != PlyEncoding::Ascii;
  out.vertexCount = static_cast<size_t>(header->elements[header->vertexElement].count);
  out.faceCount = static_cast<size_t>(header->elements[header->faceElement].count);
  return out;
}

// ----------------------------------------------------------------------------------- STL

namespace {

using Corner = std::array<float, 3>;

// OpenMesh merges STL corners that compare equal within FLT_MIN; a facet with two such
// corners would be dropped silently.
bool sameCorner(const Corner& a, const Corner& b) {
  return std::fabs(a[0] - b[0]) <= FLT_MIN && std::fabs(a[1] - b[1]) <= FLT_MIN &&
         std::fabs(a[2] - b[2]) <= FLT_MIN;
}

// Coordinates below 1e-30 (denormals and their neighbours) are read as 0. Above that, distinct
// floats differ by more than FLT_MIN, so OpenMesh's FLT_MIN corner merge is exact equality and
// a file that reads also reads back after it is written (a fuzzer found a merge that was not
// transitive among denormals).
constexpr float kTinyCoordinate = 1e-30f;
bool snapTiny(float* v) {
  if (*v == 0.0f || std::fabs(*v) >= kTinyCoordinate) return false;
  *v = 0.0f;
  return true;
}

Status checkFacet(const std::array<Corner, 3>& c, size_t facet) {
  for (int i = 0; i < 3; ++i)
    if (sameCorner(c[i], c[(i + 1) % 3]))
      return Error{"facet " + std::to_string(facet) + " is degenerate: corners " +
                   std::to_string(i) + " and " + std::to_string((i + 1) % 3) + " coincide"};
  return {};
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

Expected<PreparedMesh> prepareBinaryStl(std::string_view bytes, size_t facets) {
  if (facets == 0) return Error{"contains no faces (binary STL with 0 triangles)"};
  std::string snapped(bytes);
  for (size_t f = 0; f < facets; ++f) {
    char* rec = snapped.data() + 84 + 50 * f;
    std::array<Corner, 3> corners;
    for (int k = 0; k < 3; ++k) {
      std::memcpy(corners[k].data(), rec + 12 + 12 * k, 12);
      for (float& v : corners[k]) {
        if (!std::isfinite(v))
          return Error{"facet " + std::to_string(f) + " has a non-finite coordinate"};
        snapTiny(&v);
      }
      std::memcpy(rec + 12 + 12 * k, corners[k].data(), 12);
    }
    if (Status st = checkFacet(corners, f); !st.ok()) return st.error();
  }
  bytes = snapped;
  PreparedMesh out;
  out.positions.reserve(3 * facets);
  for (size_t f = 0; f < facets; ++f)
    for (int k = 0; k < 3; ++k) {
      glm::vec3 p;
      std::memcpy(&p[0], bytes.data() + 84 + 50 * f + 12 + 12 * k, 12);
      out.positions.push_back(p);
    }
  out.bytes = std::string(bytes);
  out.binary = true;
  out.vertexCountKnown = false;
  out.faceCount = facets;
  return out;
}

// Expects `lines` to yield the words `expected` (case-insensitive) as the next line's start.
Status expectStl(LineReader* lines, std::vector<std::string_view>* t,
                 std::initializer_list<const char*> expected, size_t args, const char* context) {
  std::string_view line;
  do {
    if (!lines->next(&line))
      return Error{std::string("truncated: the file ends inside ") + context};
    splitTokens(line, t);
  } while (t->empty());
  size_t k = 0;
  for (const char* word : expected) {
    if (k >= t->size() || !iequals((*t)[k], word)) {
      std::string want;
      for (const char* w : expected) want += std::string(want.empty() ? "" : " ") + w;
      return Error{lineError(
          lines->number(), "expected '" + want + "' in " + context + ", found " + shown((*t)[0]))};
    }
    ++k;
  }
  if (t->size() != expected.size() + args)
    return Error{lineError(lines->number(), std::string("wrong number of values in ") + context)};
  return {};
}

Expected<PreparedMesh> prepareAsciiStl(std::string_view bytes) {
  PreparedMesh out;
  out.bytes = "solid mimic\n";
  LineReader lines(bytes);
  std::vector<std::string_view> t;
  std::string_view line;
  size_t facets = 0;
  bool inSolid = false;
  while (lines.next(&line)) {
    splitTokens(line, &t);
    if (t.empty()) continue;
    const size_t ln = lines.number();
    if (!inSolid) {
      if (!iequals(t[0], "solid"))
        return Error{lineError(ln, "expected 'solid', found " + shown(t[0]))};
      inSolid = true;
      continue;
    }
    if (iequals(t[0], "endsolid")) {
      inSolid = false;
      continue;
    }
    if (!iequals(t[0], "facet"))
      return Error{lineError(ln, "expected 'facet' or 'endsolid', found " + shown(t[0]))};
    const std::string context = "facet " + std::to_string(facets);
    // The facet normal is recomputed by everyone; OpenMesh ignores it too.
    if (t.size() != 5 || !iequals(t[1], "normal"))
      return Error{lineError(ln, "expected 'facet normal nx ny nz' in " + context)};
    if (Status st = expectStl(&lines, &t, {"outer", "loop"}, 0, context.c_str()); !st.ok())
      return st.error();
    std::array<Corner, 3> corners;
    out.bytes += "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) {
      if (Status st = expectStl(&lines, &t, {"vertex"}, 3, context.c_str()); !st.ok())
        return st.error();
      for (int c = 0; c < 3; ++c) {
        if (Status st = checkFloat(t[1 + c], lines.number(), context); !st.ok()) return st.error();
        parseFloatToken(t[1 + c], &corners[k][c]);
        if (snapTiny(&corners[k][c])) t[1 + c] = "0";
      }
      appendJoined(&out.bytes, t, 0, 4);
    }
    if (Status st = expectStl(&lines, &t, {"endloop"}, 0, context.c_str()); !st.ok())
      return st.error();
    if (Status st = expectStl(&lines, &t, {"endfacet"}, 0, context.c_str()); !st.ok())
      return st.error();
    if (Status st = checkFacet(corners, facets); !st.ok()) return st.error();
    for (const Corner& c : corners) out.positions.push_back({c[0], c[1], c[2]});
    out.bytes += "endloop\nendfacet\n";
    ++facets;
  }
  if (inSolid) return Error{"truncated: no 'endsolid' after facet " + std::to_string(facets)};
  if (facets == 0) return Error{"contains no faces (ASCII STL without facets)"};
  out.bytes += "endsolid mimic\n";
  out.vertexCountKnown = false;
  out.faceCount = facets;
  return out;
}

}  // namespace

Expected<PreparedMesh> prepareStl(std::string_view bytes) {
  // Binary when the size matches the triangle count in the header (as OpenMesh decides for
  // files), even if the 80-byte header happens to start with "solid".
  if (bytes.size() >= 84) {
    uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 80, 4);  // little-endian on every platform Mimic targets
    if (84 + 50 * uint64_t(n) == bytes.size()) return prepareBinaryStl(bytes, n);
  }
  size_t first = 0;
  while (first < bytes.size() && (isSpace(bytes[first]) || bytes[first] == '\n')) ++first;
  if (bytes.size() - first >= 5 && iequals(bytes.substr(first, 5), "solid"))
    return prepareAsciiStl(bytes);
  if (bytes.size() < 84)
    return Error{"truncated or not STL: " + std::to_string(bytes.size()) +
                 " bytes, no 'solid' keyword and shorter than a binary STL header (84 bytes)"};
  uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  return Error{"truncated or garbled binary STL: the header declares " + std::to_string(n) +
               " triangles, which needs 84 + 50 * " + std::to_string(n) + " = " +
               std::to_string(84 + 50 * uint64_t(n)) + " bytes, but the file has " +
               std::to_string(bytes.size())};
}

}  // namespace mimic::detail
