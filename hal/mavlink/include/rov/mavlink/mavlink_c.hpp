// The generated MAVLink 2 C library (dialect ardupilotmega, hal/mavlink/CMakeLists.txt), the
// one place it is included from (everything else includes this header).
//
// It is not our code, so our warning policy must not apply to it, in any build type:
// - Its include directory is SYSTEM (hal/mavlink/CMakeLists.txt), which silences every warning
//   the compiler's front end finds in it.
// - That is not enough for GCC's middle-end warnings (-Wstringop-truncation and friends), which
//   are found after inlining: GCC (since 10) drops a warning for a system header only when
//   every location of its inlining stack is in a system header, and here the outermost one is
//   our caller. Seen: mavlink_msg_param_request_read_pack's strncpy of a 16-character
//   param_id (the protocol's own rule: no terminating nul at full length), inlined into
//   tests/unit/mavlink/mav_test_util.hpp at -O3 (Release), failed the README's build with
//   -Werror=stringop-truncation while -O2 did not inline that far. GCC honours a
//   `#pragma GCC diagnostic` at any location of the inlining stack, so the pragmas below, whose
//   scope is the included header's lines only, keep those warnings out of the generated code
//   while a warning located in our own code is still an error.
#pragma once

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#pragma GCC diagnostic ignored "-Wstringop-overflow"
#pragma GCC diagnostic ignored "-Wstringop-overread"
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wrestrict"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include <ardupilotmega/mavlink.h>

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
