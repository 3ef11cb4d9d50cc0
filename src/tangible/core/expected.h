// Error values for the library: every reader and builder returns Expected<T>.
// Debian 12's g++ has no std::expected in C++20, so this is a small one of our own.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace tangible {

// A failure a user can act on: the file, where in it, and what is wrong.
// `message()` is the one line the CLI prints: "PATH: byte 1234: reason".
struct Error {
  std::string path;      // the file, or empty where there is none
  std::string location;  // "byte 1234", "line 12", or empty
  std::string reason;    // a sentence, lower case, no trailing period

  std::string message() const {
    std::string out;
    if (!path.empty()) out += path + ": ";
    if (!location.empty()) out += location + ": ";
    out += reason;
    return out;
  }
};

inline Error make_error(std::string reason) { return Error{{}, {}, std::move(reason)}; }

template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : storage_(std::in_place_index<0>, std::move(value)) {}      // NOLINT: implicit by design
  Expected(Error error) : storage_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  bool has_value() const { return storage_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & {
    assert(has_value());
    return std::get<0>(storage_);
  }
  const T& value() const& {
    assert(has_value());
    return std::get<0>(storage_);
  }
  T&& value() && {
    assert(has_value());
    return std::get<0>(std::move(storage_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    assert(!has_value());
    return std::get<1>(storage_);
  }
  Error& error() {
    assert(!has_value());
    return std::get<1>(storage_);
  }

 private:
  std::variant<T, Error> storage_;
};

// Expected<void>: success or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT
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

}  // namespace tangible
