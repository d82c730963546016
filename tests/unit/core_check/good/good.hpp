// Fixture for the core/ check: words in comments and strings do not count.
// new malloc throw <iostream>
/* a block comment with new and
   malloc and throw */
#include <cmath>
#include <cstdint>
inline const char* text() { return "new malloc throw"; }
inline int renewal(int newest) { return newest + 1; }
struct NoCopy {
  NoCopy(const NoCopy&) = delete;
};
