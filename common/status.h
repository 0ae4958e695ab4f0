// Errors as values: Status says whether an operation worked and, if not, what is wrong;
// Result<T> carries either a value or the Status that explains its absence.
// Used at every I/O and parse boundary; no exceptions cross module boundaries.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace chainlab {

class Status {
 public:
  enum class Code { kOk, kInvalidArgument, kNotFound, kIoError, kFailedPrecondition, kDataLoss, kInternal };

  Status() = default;  // OK
  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string message) { return {Code::kInvalidArgument, std::move(message)}; }
  static Status NotFound(std::string message) { return {Code::kNotFound, std::move(message)}; }
  static Status IoError(std::string message) { return {Code::kIoError, std::move(message)}; }
  static Status FailedPrecondition(std::string message) { return {Code::kFailedPrecondition, std::move(message)}; }
  // Stored data is damaged (a database SQLite's quick_check finds damage in): nothing was written to it.
  static Status DataLoss(std::string message) { return {Code::kDataLoss, std::move(message)}; }
  static Status Internal(std::string message) { return {Code::kInternal, std::move(message)}; }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  // The human-readable explanation; empty when ok().
  const std::string& message() const { return message_; }

 private:
  Status(Code code, std::string message) : code_(code), message_(std::move(message)) {}
  Code code_ = Code::kOk;
  std::string message_;
};

// Either a T or a non-OK Status. REQUIRES: a Result built from a Status is never built from Ok().
template <typename T>
class Result {
 public:
  Result(T value) : state_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Status status) : state_(std::move(status)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(state_); }
  // REQUIRES: ok().
  const T& value() const& { return std::get<T>(state_); }
  T& value() & { return std::get<T>(state_); }
  T&& value() && { return std::get<T>(std::move(state_)); }
  // The error; Status::Ok() when ok().
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(state_); }

 private:
  std::variant<T, Status> state_;
};

}  // namespace chainlab
