// Counts heap allocations made by this process: a replacement global operator new (all
// forms) and, outside sanitizer builds, malloc/calloc/realloc wrappers over glibc's
// __libc_* entry points. Link alloc_counter.cpp into exactly one test binary.
#pragma once

#include <cstdint>

namespace rov::test {

/// Allocations counted since the process started (operator new + malloc family).
std::uint64_t allocation_count();
/// True when the malloc family is hooked too (not under AddressSanitizer).
bool malloc_hooked();

}  // namespace rov::test
