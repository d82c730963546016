# firmware/cmake/git_version.cmake against a scratch git repository:
#   - the header names `git rev-parse --short=12 HEAD`;
#   - a second run on the same commit does not touch the header (no rebuild);
#   - a modified tracked file gives "<commit>-dirty";
#   - a new commit rewrites the header with the new commit (no re-configure needed);
#   - outside a git checkout: FALLBACK_COMMIT, else "unknown".
#   cmake -DSCRIPT=<git_version.cmake> -DWORK=<scratch dir> -P test_version_header.cmake
cmake_minimum_required(VERSION 3.22)
find_program(GIT git REQUIRED)
file(REMOVE_RECURSE ${WORK})
set(repo ${WORK}/repo)
file(MAKE_DIRECTORY ${repo})
set(header ${WORK}/out/rov_firmware_version.h)
set(facts ${WORK}/out/rov_firmware_version.cmake)
file(MAKE_DIRECTORY ${WORK}/out)

function(git)
  execute_process(COMMAND ${GIT} -C ${repo} -c user.name=test -c user.email=test@localhost ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "git ${ARGN}: ${rc}")
  endif()
  set(git_out "${out}" PARENT_SCOPE)
endfunction()

function(run_script source_dir)
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${source_dir} -DVERSION=9.8.7 -DHEADER=${header}
                          -DFACTS=${facts} ${ARGN} -P ${SCRIPT} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "git_version.cmake failed: ${rc}")
  endif()
  file(READ ${header} h)
  set(header_text "${h}" PARENT_SCOPE)
endfunction()

function(expect_commit text)
  string(FIND "${header_text}" "#define ROV_FIRMWARE_COMMIT \"${text}\"\n" at)
  if(at LESS 0)
    message(FATAL_ERROR "expected commit \"${text}\" in the header:\n${header_text}")
  endif()
  string(FIND "${header_text}" "#define ROV_FIRMWARE_VERSION \"9.8.7\"\n" at)
  if(at LESS 0)
    message(FATAL_ERROR "expected version 9.8.7 in the header:\n${header_text}")
  endif()
endfunction()

function(mtime var)
  file(TIMESTAMP ${header} t "%s" UTC)
  set(${var} ${t} PARENT_SCOPE)
endfunction()

function(age_header)  # an old mtime, so that a rewrite within the same second is seen
  execute_process(COMMAND touch -d @1000000000 ${header} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "touch failed")
  endif()
endfunction()

git(init -q)
file(WRITE ${repo}/a.txt "one\n")
git(add a.txt)
git(commit -q -m one)
git(rev-parse --short=12 HEAD)
set(first ${git_out})
run_script(${repo})
expect_commit(${first})
include(${facts})
if(NOT ROV_FW_COMMIT STREQUAL first OR ROV_FW_DIRTY OR NOT ROV_FW_COMMIT_DATE MATCHES "^[0-9][0-9][0-9][0-9][0-9][0-9][0-9][0-9][.][0-9][0-9][0-9][0-9][0-9][0-9]$")
  message(FATAL_ERROR "facts: commit '${ROV_FW_COMMIT}' dirty '${ROV_FW_DIRTY}' date '${ROV_FW_COMMIT_DATE}'")
endif()

age_header()
run_script(${repo})
mtime(t)
if(NOT t EQUAL 1000000000)
  message(FATAL_ERROR "the header was rewritten although the commit did not change")
endif()

file(WRITE ${repo}/a.txt "two\n")
run_script(${repo})
expect_commit(${first}-dirty)
include(${facts})
if(NOT ROV_FW_DIRTY)
  message(FATAL_ERROR "facts: a modified tree is not marked dirty")
endif()

git(commit -q -a -m two)
git(rev-parse --short=12 HEAD)
set(second ${git_out})
if(second STREQUAL first)
  message(FATAL_ERROR "scratch repository: no new commit")
endif()
age_header()
run_script(${repo})
expect_commit(${second})
mtime(t)
if(t EQUAL 1000000000)
  message(FATAL_ERROR "the header was not rewritten for a new commit")
endif()

# Not a git checkout: git must not find an enclosing repository (the build tree may be
# inside one), hence the ceiling.
set(plain ${WORK}/plain/src)
file(MAKE_DIRECTORY ${plain})
set(ENV{GIT_CEILING_DIRECTORIES} ${WORK}/plain)
run_script(${plain} -DFALLBACK_COMMIT=0123abcd4567)
expect_commit(0123abcd4567)
run_script(${plain})
expect_commit(unknown)
message(STATUS "git_version.cmake: commit, unchanged, dirty, new commit, fallback, unknown: ok")
