#pragma once
// Error and Expected<T>: how the core library reports bad data.
//
// Contract: functions that read outside data (files, user parameters) return Expected<T>.
// An Error carries a one-line message that names the source (a file path, a JSON path) and
// the problem, ready to print. Programmer errors (violated preconditions) are asserts instead.
// Mimic has its own small type because clang 14, which builds the fuzzers, cannot compile
// libstdc++ 12's <expected>.

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace mimic {

struct Error {
  std::string message;
};

// Prefixes an error message with its context: withContext(e, "face.obj") -> "face.obj: ...".
inline Error withContext(Error e, const std::string& context) {
  e.message = context + ": " + e.message;
  return e;
}

template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : v_(std::move(value)) {}
  Expected(Error error) : v_(std::move(error)) {}

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    assert(ok());
    return std::get<0>(v_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<0>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<0>(std::move(v_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    assert(!ok());
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

// Expected<void>: success or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}
  static Status success() { return {}; }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const {
    assert(!ok_);
    return error_;
  }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace mimic
