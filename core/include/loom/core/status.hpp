#pragma once
// Errors are values: every fallible computation in loom returns a Status.
#include <cstdint>

namespace loom {

enum class [[nodiscard]] Status : std::uint8_t {
  ok = 0,
  non_finite_input,   ///< NaN or Inf in an input: the output was not computed
  non_finite_output,  ///< a computation produced NaN/Inf: the output is not to be used
  singular_metric,    ///< root metric not invertible: a regularised solve was used
  zero_velocity,      ///< a velocity-normalised quantity at |xd| = 0: the limit value was used
  out_of_range,       ///< an argument outside its documented range
};

/// A short, stable, human-readable name for a status.
constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::non_finite_input:
      return "non-finite input";
    case Status::non_finite_output:
      return "non-finite output";
    case Status::singular_metric:
      return "singular metric (regularised)";
    case Status::zero_velocity:
      return "zero velocity (limit used)";
    case Status::out_of_range:
      return "out of range";
  }
  return "unknown status";
}

/// Statuses that still leave a usable result (a warning, not an error).
constexpr bool is_usable(Status s) {
  return s == Status::ok || s == Status::singular_metric || s == Status::zero_velocity;
}

}  // namespace loom
