// Parser of one A50 serial sentence (PROTOCOL.md, "Serial protocol", [WLS]): `w` +
// direction (`r` from the DVL) + command + `,fields` + `*xx`, xx the CRC-8 (crc8.hpp) of
// everything before the `*` as two hex digits (the DVL always sends it; lower case per
// [WLS], upper case accepted). The line comes without its terminator (LineFramer).
//
//  - wrz,vx,vy,vz,valid(y|n),altitude,fom,cov(9 values ';'-separated),time_of_validity,
//    time_of_transmission,time(ms),status  -> kVelocity (VelocityReport; the time stamps
//    are integers [us], status an integer)
//  - wrp,time_stamp,x,y,z,pos_std,roll,pitch,yaw,status -> kPosition (PositionReport)
//  - wru,... (per transducer) -> kTransducer, not used
//  - wrx,... (deprecated velocity) -> kDeprecated, not used
//  - anything else with a good checksum (wra, wrn, wr?, wr!, wrv, ...) -> kOther
//  - kRejected: no 'w' start / no "*xx" (kNoChecksum, kSyntax), CRC mismatch
//    (kBadChecksum), wrong number of fields (kFieldCount), a number that does not parse
//    (kBadNumber), a valid flag other than y/n or a non-integral integer (kWrongType).
// Value ranges are checked by validation.hpp. No heap, no exceptions, no OS headers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "rov/dvl/types.hpp"

namespace rov::dvl {

enum class SerialKind : std::uint8_t { kVelocity, kPosition, kTransducer, kDeprecated, kOther, kRejected };

struct SerialResult {
  SerialKind kind = SerialKind::kRejected;
  RejectReason reason = RejectReason::kNone;  ///< set when kind == kRejected
};

/// Checks the "*xx" checksum of a sentence. kNone, kNoChecksum, kSyntax or kBadChecksum;
/// *body_length is the length before the '*'.
[[nodiscard]] RejectReason check_serial_checksum(const char* line, std::size_t length, std::size_t* body_length);

[[nodiscard]] SerialResult parse_serial_line(const char* line, std::size_t length, VelocityReport* velocity,
                                             PositionReport* position);

}  // namespace rov::dvl
