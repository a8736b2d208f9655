#include "mimic/util/json_reader.h"

#include <cmath>
#include <limits>

namespace mimic {

Expected<JsonReader::Json> JsonReader::parse(const std::string& text) const {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // Convert nlohmann's byte offset to line:column, which editors understand.
    size_t line = 1, col = 1;
    for (size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    const size_t colon = what.find("syntax error");
    if (colon != std::string::npos) what = what.substr(colon);
    return Error{source_ + ":" + std::to_string(line) + ":" + std::to_string(col) +
                 ": invalid JSON: " + what};
  } catch (const Json::exception& e) {
    // Not a syntax error but still bad input, e.g. a number too large for a double.
    return Error{source_ + ": invalid JSON: " + e.what()};
  }
}

std::string JsonReader::path(const std::string& parent, const std::string& key) {
  std::string escaped;
  for (char c : key) {
    if (c == '~')
      escaped += "~0";
    else if (c == '/')
      escaped += "~1";
    else
      escaped += c;
  }
  return parent + "/" + escaped;
}

std::string JsonReader::path(const std::string& parent, size_t index) {
  return parent + "/" + std::to_string(index);
}

void JsonReader::fail(const std::string& at, const std::string& message) {
  errors_.push_back(source_ + ": " + (at.empty() ? "/" : at) + ": " + message);
}

Error JsonReader::summary() const {
  std::string all;
  for (const std::string& e : errors_) all += (all.empty() ? "" : "\n") + e;
  return Error{all};
}

Status JsonReader::checkFormat(const Json& root, const std::string& format, long long version,
                               const std::string& what) {
  const std::string found = string(root, "", "format", "");
  if (ok() && found != format)
    return Error{source_ + ": /format: \"" + found + "\" is not " + what};
  const long long v = integer(root, "", "version", 0);
  if (ok() && v != version)
    return Error{source_ + ": /version: version " + std::to_string(v) +
                 " is not supported (this Mimic reads version " + std::to_string(version) + ")"};
  return {};  // a missing or mistyped member is recorded with the other problems
}

const JsonReader::Json* JsonReader::member(const Json& obj, const std::string& at, const char* key,
                                           bool required) {
  if (!obj.is_object()) {
    fail(at, "must be an object");
    return nullptr;
  }
  auto it = obj.find(key);
  if (it == obj.end()) {
    if (required) fail(path(at, key), "is missing");
    return nullptr;
  }
  return &*it;
}

double JsonReader::number(const Json& obj, const std::string& at, const char* key, double fallback,
                          bool required) {
  const Json* v = member(obj, at, key, required);
  if (!v) return fallback;
  if (!v->is_number()) {
    fail(path(at, key), "must be a number");
    return fallback;
  }
  const double d = v->get<double>();
  if (!std::isfinite(d)) {
    fail(path(at, key), "must be finite");
    return fallback;
  }
  return d;
}

long long JsonReader::integer(const Json& obj, const std::string& at, const char* key,
                              long long fallback, bool required) {
  const Json* v = member(obj, at, key, required);
  if (!v) return fallback;
  if (!v->is_number_integer()) {
    fail(path(at, key), "must be an integer");
    return fallback;
  }
  return v->get<long long>();
}

std::string JsonReader::string(const Json& obj, const std::string& at, const char* key,
                               const std::string& fallback, bool required) {
  const Json* v = member(obj, at, key, required);
  if (!v) return fallback;
  if (!v->is_string()) {
    fail(path(at, key), "must be a string");
    return fallback;
  }
  return v->get<std::string>();
}

bool JsonReader::boolean(const Json& obj, const std::string& at, const char* key, bool fallback,
                         bool required) {
  const Json* v = member(obj, at, key, required);
  if (!v) return fallback;
  if (!v->is_boolean()) {
    fail(path(at, key), "must be true or false");
    return fallback;
  }
  return v->get<bool>();
}

const JsonReader::Json* JsonReader::object(const Json& obj, const std::string& at, const char* key,
                                           bool required) {
  const Json* v = member(obj, at, key, required);
  if (v && !v->is_object()) {
    fail(path(at, key), "must be an object");
    return nullptr;
  }
  return v;
}

const JsonReader::Json* JsonReader::array(const Json& obj, const std::string& at, const char* key,
                                          bool required) {
  const Json* v = member(obj, at, key, required);
  if (v && !v->is_array()) {
    fail(path(at, key), "must be an array");
    return nullptr;
  }
  return v;
}

bool JsonReader::vector(const Json& value, const std::string& at, size_t n, double* out) {
  if (!value.is_array() || value.size() != n) {
    fail(at, "must be an array of " + std::to_string(n) + " numbers");
    return false;
  }
  for (size_t k = 0; k < n; ++k) {
    if (!value[k].is_number() || !std::isfinite(value[k].get<double>())) {
      fail(path(at, k), "must be a finite number");
      return false;
    }
    out[k] = value[k].get<double>();
  }
  return true;
}

}  // namespace mimic
