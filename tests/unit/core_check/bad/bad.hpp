// Fixture for the core/ check: every line below must be reported.
// clang-format off
#include <iostream>
#include <sys/time.h>
#include <thread>
inline int* leak() { return new int(3); }
inline void* raw() { return malloc(4); }
inline void oops() { throw 1; }
