# Fails when a file under ROOT uses something core/ must not: OS or I/O headers, threads,
# containers that allocate, heap allocation, exceptions or RTTI. Comments and string
# literals are removed first so that prose does not trip the check.
# Usage: cmake -DROOT=<dir> [-DSTAMP=<file>] -P check_core.cmake
if(NOT ROOT)
  message(FATAL_ERROR "check_core: ROOT not set")
endif()
file(GLOB_RECURSE files ${ROOT}/*.hpp ${ROOT}/*.h ${ROOT}/*.cpp ${ROOT}/*.cc)
set(forbidden_headers
  "sys/[^>]*" "linux/[^>]*" "unistd\\.h" "fcntl\\.h" "pthread\\.h" "thread" "mutex" "atomic"
  "iostream" "fstream" "sstream" "ostream" "istream" "cstdio" "stdio\\.h" "chrono" "string"
  "vector" "map" "unordered_map" "list" "deque" "functional" "memory" "exception"
  "stdexcept" "typeinfo" "cstdlib" "stdlib\\.h")
set(word_pre "(^|[^A-Za-z0-9_])")
set(word_post "([^A-Za-z0-9_]|$)")
set(forbidden_words new malloc calloc realloc free throw try catch typeid dynamic_cast
    printf fopen)
set(violations "")
foreach(f IN LISTS files)
  file(READ ${f} text)
  # Strip block comments, line comments and string/char literals.
  string(REGEX REPLACE "/\\*([^*]|\\*+[^*/])*\\*+/" " " text "${text}")
  string(REGEX REPLACE "//[^\n]*" "" text "${text}")
  # Includes are checked before literals are removed ("..." includes are our own headers).
  string(REGEX MATCHALL "#[ \t]*include[ \t]*<[^>\n]*>" incs "${text}")
  foreach(inc IN LISTS incs)
    foreach(h IN LISTS forbidden_headers)
      if(inc MATCHES "<${h}>")
        list(APPEND violations "${f}: forbidden header ${inc}")
      endif()
    endforeach()
  endforeach()
  string(REGEX REPLACE "\"([^\"\\\\\n]|\\\\.)*\"" "\"\"" text "${text}")
  string(REGEX REPLACE "'([^'\\\\\n]|\\\\.)*'" "''" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  foreach(line IN LISTS lines)
    foreach(w IN LISTS forbidden_words)
      if(line MATCHES "${word_pre}${w}${word_post}")
        string(STRIP "${line}" l)
        list(APPEND violations "${f}: forbidden '${w}': ${l}")
      endif()
    endforeach()
  endforeach()
endforeach()
if(violations)
  list(JOIN violations "\n  " msg)
  message(FATAL_ERROR "core/ must stay OS-free, I/O-free, heap-free and exception-free:\n  ${msg}")
endif()
if(STAMP)
  file(TOUCH ${STAMP})
endif()
