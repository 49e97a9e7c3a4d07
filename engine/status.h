// Status: the result of an operation that can fail for a reason the caller should report
// (a bad option, an unreadable or unsupported image). Broken contracts abort instead
// (GESTALT_CHECK); "nothing found" is a normal, successful result.
#pragma once

#include <cstdio>
#include <string>
#include <utility>

namespace gestalt {

enum class StatusCode { kOk, kInvalidArgument, kNotFound, kUnsupported, kDataLoss };

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
inline Status DataLoss(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }

// An option's value within [lo, hi], or an InvalidArgument naming it (`name` as in `gestalt
// detect --set`).
inline Status InRange(const std::string& name, double value, double lo, double hi) {
  if (value >= lo && value <= hi) return Status::Ok();  // false for NaN
  char range[96];
  std::snprintf(range, sizeof(range), " must be in [%g, %g], got %g", lo, hi, value);
  return InvalidArgument(name + range);
}

}  // namespace gestalt
