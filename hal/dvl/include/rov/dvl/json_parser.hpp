// Parser of one A50 JSON line (TCP port 16171, one message per line;
// PROTOCOL.md, "Network" and "TCP JSON protocol", [WLJ]).
//
// Library: RapidJSON 1.1.0 (Debian 12 rapidjson-dev), its SAX Reader with in-situ parsing
// of the line buffer: strings are decoded in place, numbers are converted on the fly and
// the handler below fills a flat struct, so a parse allocates nothing (the reader's stack
// allocator is a stub that is never called, asserted by the tests) and throws nothing.
// Flags: in-situ, UTF-8 validation; NaN/Infinity literals and comments are refused; the
// whole line must be one JSON object. Recursion is bounded: the handler aborts beyond
// kMaxJsonDepth nested containers.
//
// Guard (RapidJSON 1.1.0, CVE-2024-38517): a negative exponent near 2^31 digits long
// overflows `int` in its ParseNumber and can index its power-of-ten table out of bounds.
// A line with an exponent of 4 or more digits after a digit (e.g. 1e-2147483639) is
// therefore refused before RapidJSON sees it (kNumberGuard); no DVL number has one.
//
// Messages:
//  - "velocity": vx, vy, vz, fom, covariance (3 arrays of 3 numbers), altitude,
//    velocity_valid (bool), status (integer), time_of_validity, time_of_transmission
//    (integers [us]), time [ms] are required; transducers, format and unknown members are
//    ignored. -> kVelocity
//  - "position_local": ts, x, y, z, std, roll, pitch, yaw, status (integer) required.
//    -> kPosition
//  - "velocity_water" (water tracking: velocity relative to the water, not the bottom)
//    -> kWaterVelocity, not used. Any other type ("response", ...) -> kOtherType.
//  - kRejected with the reason: syntax, not an object, too deep, number guard, duplicate
//    member, no/non-string type, a required member missing or of the wrong JSON type
//    (a number where a bool is needed, a non-integral status...). Value ranges are checked
//    by validation.hpp, not here.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/dvl/types.hpp"

namespace rov::dvl {

inline constexpr int kMaxJsonDepth = 8;

enum class JsonKind : std::uint8_t { kVelocity, kPosition, kWaterVelocity, kOtherType, kRejected };

struct JsonResult {
  JsonKind kind = JsonKind::kRejected;
  RejectReason reason = RejectReason::kNone;  ///< set when kind == kRejected
};

/// Parses line[0, length) in place (the buffer is modified); line[length] must be '\0'
/// (LineFramer guarantees it). Fills *velocity or *position according to the kind.
[[nodiscard]] JsonResult parse_json_line(char* line, std::size_t length, VelocityReport* velocity,
                                         PositionReport* position);

/// Calls into the reader's stack allocator (must stay 0: the parse is heap-free).
[[nodiscard]] std::uint64_t json_stack_allocator_calls();

}  // namespace rov::dvl
