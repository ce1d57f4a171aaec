// One error type for bad input and I/O failures (STYLE.md habit 7). Exceptions never cross a
// target; functions that can fail on input return Result<T> or Status.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "common/core/check.hpp"

namespace terramesh {

// Kinds mirror the gRPC status codes the server maps them to (docs/api.md).
enum class ErrorCode {
  kInvalidArgument,     // bad input: a malformed file, a NaN, a bad parameter
  kNotFound,            // an unknown id, a missing file
  kFailedPrecondition,  // the operation is illegal in the current state
  kOutOfRange,          // e.g. a goal off the mesh
  kUnavailable,         // a device or a link that does not answer
  kDeadlineExceeded,    // a timeout
  kAlreadyExists,
  kDataLoss,  // corrupt or truncated stored data
  kInternal,
  kUnauthenticated,    // no valid credentials: no certificate, an unknown CA, a wrong token
  kPermissionDenied,   // a known caller whose role does not allow the call
  kResourceExhausted,  // a bounded resource is full (subscriptions, a store's byte budget)
};

std::string_view ToString(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;  // names what was wrong: the file, the field, the value

  // "invalid_argument: scan.ply: line 12: expected 3 coordinates"
  std::string ToString() const;
};

inline Error InvalidArgument(std::string message) {
  return {ErrorCode::kInvalidArgument, std::move(message)};
}
inline Error NotFound(std::string message) { return {ErrorCode::kNotFound, std::move(message)}; }
inline Error FailedPrecondition(std::string message) {
  return {ErrorCode::kFailedPrecondition, std::move(message)};
}
inline Error OutOfRange(std::string message) {
  return {ErrorCode::kOutOfRange, std::move(message)};
}
inline Error Unavailable(std::string message) {
  return {ErrorCode::kUnavailable, std::move(message)};
}
inline Error DataLoss(std::string message) { return {ErrorCode::kDataLoss, std::move(message)}; }
inline Error Internal(std::string message) { return {ErrorCode::kInternal, std::move(message)}; }
inline Error AlreadyExists(std::string message) {
  return {ErrorCode::kAlreadyExists, std::move(message)};
}
inline Error Unauthenticated(std::string message) {
  return {ErrorCode::kUnauthenticated, std::move(message)};
}
inline Error PermissionDenied(std::string message) {
  return {ErrorCode::kPermissionDenied, std::move(message)};
}
inline Error ResourceExhausted(std::string message) {
  return {ErrorCode::kResourceExhausted, std::move(message)};
}

// A value or an Error.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : data_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    TM_CHECK(ok()) << "Result::value() on error: " << error().ToString();
    return std::get<T>(data_);
  }
  T& value() & {
    TM_CHECK(ok()) << "Result::value() on error: " << error().ToString();
    return std::get<T>(data_);
  }
  T&& value() && {
    TM_CHECK(ok()) << "Result::value() on error: " << error().ToString();
    return std::get<T>(std::move(data_));
  }
  const Error& error() const {
    TM_CHECK(!ok()) << "Result::error() on a value";
    return std::get<Error>(data_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  std::variant<T, Error> data_;
};

// Success or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT: implicit by design
  static Status Ok() { return {}; }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const {
    TM_CHECK(!ok_) << "Status::error() on success";
    return error_;
  }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace terramesh

// Propagate an error from an expression returning Status or Result<T>.
#define TM_RETURN_IF_ERROR(expr)                     \
  do {                                               \
    auto tm_status_ = (expr);                        \
    if (!tm_status_.ok()) return tm_status_.error(); \
  } while (false)
