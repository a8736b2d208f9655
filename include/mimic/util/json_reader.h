#pragma once
// JsonReader: typed access to JSON from outside (masks, scenes, landmarks, profiles) that
// collects every problem with its JSON pointer path ("reference.json: /wrinkles/3/line: must
// be an integer") instead of throwing at the first one.
//
// Usage: parse with JsonReader::parse (syntax errors give line and column), read fields with
// the typed getters (each returns a fallback value and records an error when the field is
// missing or of the wrong type), then check ok() / summary() once.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mimic/util/expected.h"

namespace mimic {

class JsonReader {
 public:
  using Json = nlohmann::json;

  explicit JsonReader(std::string source) : source_(std::move(source)) {}

  // Parses text; on a syntax error returns an Error naming the source, line and column.
  Expected<Json> parse(const std::string& text) const;

  // Child path: path("/wrinkles", 3) == "/wrinkles/3".
  static std::string path(const std::string& parent, const std::string& key);
  static std::string path(const std::string& parent, size_t index);

  // Getters: `obj` must be an object; `at` is obj's own path. `required` fields that are
  // missing are errors; optional ones return `fallback` silently.
  double number(const Json& obj, const std::string& at, const char* key, double fallback,
                bool required = true);
  long long integer(const Json& obj, const std::string& at, const char* key, long long fallback,
                    bool required = true);
  std::string string(const Json& obj, const std::string& at, const char* key,
                     const std::string& fallback, bool required = true);
  bool boolean(const Json& obj, const std::string& at, const char* key, bool fallback,
               bool required = true);
  // Returns the member when it has the given type (object or array), else nullptr.
  const Json* object(const Json& obj, const std::string& at, const char* key, bool required = true);
  const Json* array(const Json& obj, const std::string& at, const char* key, bool required = true);
  // An array of exactly n finite numbers.
  bool vector(const Json& value, const std::string& at, size_t n, double* out);

  void fail(const std::string& at, const std::string& message);
  bool ok() const { return errors_.empty(); }
  const std::vector<std::string>& errors() const { return errors_; }
  // All errors, one per line; the first line also serves as a one-line message.
  Error summary() const;

  // The "format" and "version" members every Mimic JSON file opens with: an error naming the
  // source when the format is not `format` (described as `what`, "a Mimic scene") or the
  // version is not `version`. Missing or mistyped members are recorded like any other.
  Status checkFormat(const Json& root, const std::string& format, long long version,
                     const std::string& what);

 private:
  const Json* member(const Json& obj, const std::string& at, const char* key, bool required);

  std::string source_;
  std::vector<std::string> errors_;
};

}  // namespace mimic
