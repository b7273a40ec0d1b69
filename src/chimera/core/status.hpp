// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Errors are values: every fallible public function returns a Status or a Result<T>.
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace chimera {

enum class ErrorKind {
  BadInput,  // the caller's data or arguments are wrong (CLI exit code 2)
  Internal,  // our failure or the environment's (CLI exit code 1)
};

struct Error {
  ErrorKind kind = ErrorKind::BadInput;
  std::string file;     // the file the problem is in; may be empty
  std::string message;  // one line, no trailing period
  // "FILE: message", or "message" when no file is known.
  std::string what() const { return file.empty() ? message : file + ": " + message; }
};

// Thrown inside readers and algorithms, converted to Error at the public boundary by guard().
struct InputError : std::runtime_error {
  explicit InputError(const std::string& m) : std::runtime_error(m) {}
};

class Status {
 public:
  Status() = default;
  Status(Error e) : error_(std::move(e)) {}  // NOLINT: implicit by design
  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

template <class T>
class Result {
 public:
  Result(T v) : v_(std::move(v)) {}        // NOLINT
  Result(Error e) : v_(std::move(e)) {}    // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() { return value(); }
  const Error& error() const { return std::get<1>(v_); }
  Status status() const { return ok() ? Status() : Status(error()); }

 private:
  std::variant<T, Error> v_;
};

inline Error bad_input(std::string file, std::string message) {
  return Error{ErrorKind::BadInput, std::move(file), std::move(message)};
}
inline Error internal_error(std::string file, std::string message) {
  return Error{ErrorKind::Internal, std::move(file), std::move(message)};
}

// Runs f(), mapping InputError to a BadInput error and any other exception to an Internal one,
// both tagged with `file`. f returns T (wrapped into Result<T>) or Status.
template <class F>
auto guard(const std::string& file, F&& f) -> std::conditional_t<
    std::is_same_v<decltype(f()), void>, Status,
    std::conditional_t<std::is_same_v<decltype(f()), Status>, Status, Result<decltype(f())>>> {
  using R = decltype(f());
  try {
    if constexpr (std::is_same_v<R, void>) {
      f();
      return Status();
    } else {
      return f();
    }
  } catch (const InputError& e) {
    return bad_input(file, e.what());
  } catch (const std::bad_alloc&) {
    return internal_error(file, "out of memory");
  } catch (const std::exception& e) {
    return internal_error(file, e.what());
  }
}

}  // namespace chimera
