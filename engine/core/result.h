// Errors as values. The engine never aborts the process: every fallible call returns a Result
// that carries either the value or an Error naming what went wrong (and, for bad settings, the
// field path in the case file's spelling, so the server can hand it on unchanged).
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace sabodem {

enum class ErrorCode {
  kInvalidArgument,  // a setting is out of its range; `field` names it
  kInstability,      // the run blew up (NaN, energy runaway, overlap); message names step and time
  kLimitExceeded,    // a resource limit (elements, steps, bytes, wall time) was hit
  kCancelled,        // a caller asked the run to stop
  kIo,               // reading or writing a file failed
  kAlreadyExists,    // a name (a request id) is taken by something else; `field` names it
  kNotFound,         // no such thing (a job id)
  kFailedPrecondition,  // the request is fine, the state is not (deleting a running job)
  kInternal,            // a bug: an invariant did not hold
};

const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;
  std::string field;  // e.g. "dam.width_m"; empty when the error is not about one setting

  static Error invalid(std::string field, std::string message) {
    return Error{ErrorCode::kInvalidArgument, std::move(message), std::move(field)};
  }
  // "dam.width_m: must be <= 0.3 (flume width), got 0.4"
  std::string to_string() const;
};

// A minimal std::expected (C++23) stand-in: holds a T or an Error.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design, like std::expected
  Result(Error error) : v_(std::move(error)) {}  // NOLINT

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const Error& error() const { return std::get<1>(v_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

using Status = Result<void>;

}  // namespace sabodem
