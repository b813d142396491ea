#pragma once
// Status codes and a minimal Expected<T> for code that may not throw.
// Real-time safe: no allocation, trivially copyable when T is.

#include <cstdint>
#include <type_traits>
#include <utility>

namespace gk {

enum class Status : std::uint8_t {
  kOk = 0,
  kWouldBlock,   // nothing to receive / queue momentarily full
  kTimeout,      // a deadline passed
  kFull,         // fixed capacity exhausted
  kEmpty,        // nothing there
  kInvalid,      // argument outside its contract
  kOutOfRange,   // value outside its physical or configured range
  kMalformed,    // bytes that do not parse
  kUnsupported,  // feature not available on this platform
  kBusOff,       // CAN controller is bus-off
  kIoError,      // OS call failed
  kFault,        // a latched fault blocks the request
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kWouldBlock:
      return "would-block";
    case Status::kTimeout:
      return "timeout";
    case Status::kFull:
      return "full";
    case Status::kEmpty:
      return "empty";
    case Status::kInvalid:
      return "invalid";
    case Status::kOutOfRange:
      return "out-of-range";
    case Status::kMalformed:
      return "malformed";
    case Status::kUnsupported:
      return "unsupported";
    case Status::kBusOff:
      return "bus-off";
    case Status::kIoError:
      return "io-error";
    case Status::kFault:
      return "fault";
  }
  return "unknown";
}

constexpr bool ok(Status s) {
  return s == Status::kOk;
}

// Either a T or a non-ok Status. T must be default-constructible (kept simple for the firmware).
template <typename T>
class Expected {
 public:
  static_assert(std::is_default_constructible_v<T>, "Expected<T> needs a default-constructible T");
  constexpr Expected(T value) : value_(std::move(value)), status_(Status::kOk) {}  // NOLINT implicit
  constexpr Expected(Status error) : status_(error) {}                             // NOLINT implicit

  constexpr bool has_value() const { return status_ == Status::kOk; }
  constexpr explicit operator bool() const { return has_value(); }
  constexpr Status status() const { return status_; }
  // Precondition: has_value(). Reading the value of an error gives the default T.
  constexpr const T& value() const { return value_; }
  constexpr T& value() { return value_; }
  constexpr const T& operator*() const { return value_; }
  constexpr const T* operator->() const { return &value_; }
  constexpr T value_or(T fallback) const { return has_value() ? value_ : fallback; }

 private:
  T value_{};
  Status status_;
};

}  // namespace gk
