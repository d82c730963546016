# Fails when the linked bare-metal image contains any symbol of the heap, C++ exceptions
# or stdio (so nothing of it was pulled in), then prints flash and RAM use.
# Usage: cmake -DNM=<arm-none-eabi-nm> -DSIZE=<arm-none-eabi-size> -DELF=<image>
#              [-DSTAMP=<file>] -P check_image.cmake
cmake_minimum_required(VERSION 3.22)  # IN_LIST (CMP0057) in script mode
foreach(v NM SIZE ELF)
  if(NOT ${v})
    message(FATAL_ERROR "check_image: ${v} not set")
  endif()
endforeach()

# Exact symbol names (defined or undefined). Heap: malloc & co. and their reentrant _r
# forms, the sbrk that would feed them, C++ operator new/delete (mangled, 32-bit size_t).
# Exceptions: the allocation, throw and catch entry points and the personality routine.
# stdio: the printf family (newlib-nano's _printf_r, iprintf ... included) and puts.
set(forbidden
  malloc free calloc realloc memalign _malloc_r _free_r _calloc_r _realloc_r _memalign_r
  _sbrk _sbrk_r
  _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj
  __cxa_allocate_exception __cxa_throw __cxa_begin_catch __cxa_end_catch __cxa_rethrow
  __gxx_personality_v0
  printf _printf_r iprintf _iprintf_r fprintf _fprintf_r vfprintf _vfprintf_r vfiprintf
  _vfiprintf_r sprintf snprintf vsnprintf puts _puts_r)

execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_image: ${NM} ${ELF} failed (${rc})")
endif()
string(REPLACE "\n" ";" lines "${syms}")
set(found "")
foreach(line IN LISTS lines)
  # "<address> <type> <name>" or, undefined, "         U <name>"
  if(line MATCHES "^[0-9a-fA-F ]+ [A-Za-z] ([^ ]+)$")
    if(CMAKE_MATCH_1 IN_LIST forbidden)
      list(APPEND found "${CMAKE_MATCH_1}")
    endif()
  endif()
endforeach()
if(found)
  list(REMOVE_DUPLICATES found)
  list(JOIN found ", " msg)
  # Who asked for them: the linker map's "Archive member included to satisfy reference
  # by file (symbol)" pairs, "<member>\n    <referrer> (<symbol>)".
  set(why "")
  string(REGEX REPLACE "\\.elf$" ".map" map "${ELF}")
  if(EXISTS "${map}")
    file(READ "${map}" maptext)
    foreach(sym IN LISTS found)
      string(REGEX MATCHALL "\n[ ]+[^ \n][^\n]* \\(${sym}\\)" refs "${maptext}")
      foreach(r IN LISTS refs)
        string(STRIP "${r}" r)
        string(APPEND why "\n  ${r}")
      endforeach()
    endforeach()
  endif()
  message(FATAL_ERROR "${ELF} pulls in heap, exception or stdio code: ${msg}\n"
                      "referenced by (file (symbol)), from ${map}:${why}\n"
                      "For the function in an object: arm-none-eabi-objdump -r <object> | grep -e 'RELOCATION' -e <symbol>")
endif()

# Berkeley format: text (code, rodata, vectors, exidx, init_array), data, bss.
execute_process(COMMAND ${SIZE} --format=berkeley ${ELF} OUTPUT_VARIABLE sz RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT sz MATCHES "\n *([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)")
  message(FATAL_ERROR "check_image: ${SIZE} ${ELF} failed")
endif()
math(EXPR flash "${CMAKE_MATCH_1} + ${CMAKE_MATCH_2}")
math(EXPR ram "${CMAKE_MATCH_2} + ${CMAKE_MATCH_3}")
message("${sz}")
message("rov_core_m7: no heap, exception or stdio symbols; "
        "flash ${flash} B (text ${CMAKE_MATCH_1} + data ${CMAKE_MATCH_2}), "
        "static RAM ${ram} B (data ${CMAKE_MATCH_2} + bss ${CMAKE_MATCH_3}) + 8 KiB stack reserve")
if(STAMP)
  file(WRITE ${STAMP} "flash ${flash}\nram ${ram}\n")
endif()
