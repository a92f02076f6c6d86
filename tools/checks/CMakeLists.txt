# Build checks on the dsp library, as ctest tests labelled "checks":
#   check_dsp_lib, check_track_lib      no heap / exceptions / RTTI / soft-float / FP
#                                       instructions in libmocapi_dsp.a and
#                                       libmocapi_track.a, seen with the
#                                       toolchain's nm and objdump (cross binutils in the
#                                       aarch64/armhf builds)
#   check_dsp_lib_catches_fp_and_heap   negative: a planted-violation library must fail
#   check_dsp_includes                  dsp/ includes only the allowlist
#   check_dsp_includes_catches_violations  negative: planted bad includes must fail
#   check_format                        the .clang-format ratchet (host builds)
#   check_format_catches_violations     negative: a planted misformatted file must fail
#   check_comment_commits               no comment names a commit (sources, CMake, scripts)
#   check_comment_commits_catches_violations  negative: planted commit ids must fail
#
# tools/ is configured before the top level calls enable_testing(), so add_test()
# here would be dropped; the tests are written to a ctest include file (generator
# expressions resolved by file(GENERATE)) that the top-level test file includes.
if(NOT MOCAPI_BUILD_TESTS)
  return()
endif()
find_program(MOCAPI_BASH bash REQUIRED)
set(_checks ${CMAKE_CURRENT_SOURCE_DIR})

# Arch name for the checker from the target processor.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(MOCAPI_CHECK_ARCH x86_64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(MOCAPI_CHECK_ARCH aarch64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  set(MOCAPI_CHECK_ARCH arm)
else()
  set(MOCAPI_CHECK_ARCH "")
endif()

set(_tests "")
# _check_test(NAME TIMEOUT ARGS...): one ctest entry, label "checks".
macro(_check_test name timeout)
  set(_cmd "")
  foreach(a IN ITEMS ${ARGN})
    string(APPEND _cmd " [==[${a}]==]")
  endforeach()
  string(APPEND _tests "add_test([==[${name}]==]${_cmd})\n"
    "set_tests_properties([==[${name}]==] PROPERTIES LABELS checks TIMEOUT ${timeout})\n")
endmacro()

if(MOCAPI_CHECK_ARCH AND CMAKE_NM AND CMAKE_OBJDUMP)
  _check_test(check_dsp_lib 120
    ${MOCAPI_BASH} ${_checks}/check-dsp-lib.sh $<TARGET_FILE:mocapi_dsp>
    ${CMAKE_NM} ${CMAKE_OBJDUMP} ${MOCAPI_CHECK_ARCH})
  _check_test(check_track_lib 120
    ${MOCAPI_BASH} ${_checks}/check-dsp-lib.sh $<TARGET_FILE:mocapi_track>
    ${CMAKE_NM} ${CMAKE_OBJDUMP} ${MOCAPI_CHECK_ARCH})

  # A tiny library full of violations, compiled like ordinary code (no
  # -mgeneral-regs-only). Never linked; built with everything else.
  add_library(mocapi_checks_bad_fixture STATIC ${_checks}/fixtures/bad_fp_heap.cpp)
  target_compile_options(mocapi_checks_bad_fixture PRIVATE -O2)
  _check_test(check_dsp_lib_catches_fp_and_heap 120
    ${MOCAPI_BASH} ${_checks}/expect-fail.sh
    "forbidden symbol malloc" "forbidden symbol _Znw" "FP (arithmetic|instruction|conversion)"
    -- ${MOCAPI_BASH} ${_checks}/check-dsp-lib.sh $<TARGET_FILE:mocapi_checks_bad_fixture>
    ${CMAKE_NM} ${CMAKE_OBJDUMP} ${MOCAPI_CHECK_ARCH})
else()
  message(STATUS "tools/checks: no nm/objdump or unknown arch '${CMAKE_SYSTEM_PROCESSOR}': check_dsp_lib not registered")
endif()

_check_test(check_dsp_includes 60
  ${MOCAPI_BASH} ${_checks}/check-dsp-includes.sh ${PROJECT_SOURCE_DIR}/dsp)
_check_test(check_dsp_includes_catches_violations 60
  ${MOCAPI_BASH} ${_checks}/expect-fail.sh "<vector>" "<unistd.h>" "hal/camera.hpp"
  -- ${MOCAPI_BASH} ${_checks}/check-dsp-includes.sh ${_checks}/fixtures/bad_dsp)

# No comment names a commit (check-comment-commits.sh): history goes in commit messages.
_check_test(check_comment_commits 60
  ${MOCAPI_BASH} ${_checks}/check-comment-commits.sh ${PROJECT_SOURCE_DIR} "^tools/checks/fixtures/")
_check_test(check_comment_commits_catches_violations 60
  ${MOCAPI_BASH} ${_checks}/expect-fail.sh "bad\\.cpp:4: b274e73" "bad\\.cpp:8: 4de9a94f"
  "CMakeLists\\.txt:2: a2627e6" "run\\.sh:3: 84a5277f"
  -- ${MOCAPI_BASH} ${_checks}/check-comment-commits.sh ${_checks}/fixtures/commit_comments)

# The .clang-format ratchet (check-format.sh): every C/C++ file of the tree but those on
# format-pending.txt is as clang-format writes it; a planted misformatted file and a list
# entry naming no file must fail. Host builds only (it reads sources, not target code).
find_program(MOCAPI_CLANG_FORMAT NAMES clang-format clang-format-14)
if(NOT CMAKE_CROSSCOMPILING)
  if(NOT MOCAPI_CLANG_FORMAT)
    message(FATAL_ERROR "clang-format not found: install clang-format (bash tools/deps.sh)")
  endif()
  _check_test(check_format 60
    ${MOCAPI_BASH} ${_checks}/check-format.sh ${MOCAPI_CLANG_FORMAT} ${PROJECT_SOURCE_DIR}
    ${_checks}/format-pending.txt "^tools/checks/fixtures/")
  _check_test(check_format_catches_violations 60
    ${MOCAPI_BASH} ${_checks}/expect-fail.sh "bad\\.cpp" "names missing\\.cpp, which is not a file"
    -- ${MOCAPI_BASH} ${_checks}/check-format.sh ${MOCAPI_CLANG_FORMAT} ${_checks}/fixtures/bad_format
    ${_checks}/fixtures/bad_format/pending.txt)
endif()

# What the checks read, for the target test-programs (tests/CMakeLists.txt).
set_property(GLOBAL APPEND PROPERTY MOCAPI_TEST_PROGRAMS "mocapi_dsp:checks" "mocapi_track:checks"
  "mocapi_checks_bad_fixture:checks")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/checks_tests.cmake CONTENT "${_tests}")
set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY TEST_INCLUDE_FILES
  ${CMAKE_CURRENT_BINARY_DIR}/checks_tests.cmake)
