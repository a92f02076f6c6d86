# GoogleTest suite. GoogleTest is built from Debian's `googletest` source package so
# that the same tests build for the host and for cross targets (run under qemu-user
# through CMAKE_CROSSCOMPILING_EMULATOR).
set(MOCAPI_GTEST_SRC "/usr/src/googletest" CACHE PATH "GoogleTest sources (Debian package googletest)")
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
add_subdirectory(${MOCAPI_GTEST_SRC} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL SYSTEM)
include(GoogleTest)

# mocapi_test_programs(TARGETS t... LABELS l...): the targets that tests with these labels run
# (test executables, and the programs they start). The target `test-programs` builds those of
# the tests CI selects (MOCAPI_TEST_PROGRAMS_LABELS / _EXCLUDE, the regexes of ctest -L / -LE),
# so a stage that runs a subset builds only what the subset needs. Recorded in a global property
# (tools/checks, configured before this file, appends to it directly).
function(mocapi_test_programs)
  cmake_parse_arguments(P "" "" "TARGETS;LABELS" ${ARGN})
  list(JOIN P_LABELS "," _labels)
  foreach(t IN LISTS P_TARGETS)
    set_property(GLOBAL APPEND PROPERTY MOCAPI_TEST_PROGRAMS "${t}:${_labels}")
  endforeach()
endfunction()

# mocapi_test_runs_mocapi(TARGET): the test program starts the mocapi program. MOCAPI_BIN names
# it; in cross builds MOCAPI_RUN_PREFIX is the emulator the test itself runs under, so the ARM
# mocapi runs too (support/mocapi_command.hpp puts the two together). Not for VM tests, which run
# mocapi natively in the guest.
function(mocapi_test_runs_mocapi target)
  target_compile_definitions(${target} PRIVATE MOCAPI_BIN="$<TARGET_FILE:mocapi>")
  add_dependencies(${target} mocapi)
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
    target_compile_definitions(${target} PRIVATE MOCAPI_RUN_PREFIX="${emulator}")
  endif()
endfunction()

# mocapi_add_test(NAME SOURCES a.cpp b.cpp LIBS x y [LABELS l1 l2] [TIMEOUT s])
# One executable per call, linked with tests/support (mocapi_test_support); its tests are
# discovered at test time (works under an emulator).
# Labels: dsp, geometry, firmware, hal, e2e, vm, slow — CI picks subsets by label.
function(mocapi_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  mocapi_test_programs(TARGETS ${name} LABELS ${T_LABELS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} mocapi_test_support mocapi_gtest_main mocapi_warnings)
  target_compile_definitions(${name} PRIVATE MOCAPI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
    PROPERTIES TIMEOUT ${T_TIMEOUT})
  # gtest_discover_tests flattens its PROPERTIES list, so a second label would be read as a
  # property name. The labels are set instead by a ctest include that runs after discovery,
  # on the test names discovery leaves in ${name}_TESTS.
  # The same include replaces discovery's skip regex ("[  SKIPPED ]" in the output) by the exit
  # code 77 of tests/support/gtest_main.cpp: with the regex, a suite whose set-up failed reads
  # as skipped.
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file}
    "if(DEFINED ${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\"\n    SKIP_REGULAR_EXPRESSION \"\" SKIP_RETURN_CODE 77)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

# mocapi_add_vm_test(NAME COMMAND <target or program> [args...] [SETUP vivid gpio-sim vimc]
#                    [LABELS l1 l2] [TIMEOUT s] [MEM MB])
# Runs the command inside the test VM with real kernel drivers (tools/vm/README.md): the amd64
# guest for a host build, the arm64 guest (on the board's qemu_cpu) for an arm64 cross build,
# never under qemu-user. A target as COMMAND runs its built file; the whole program is one
# test (one boot). Label `vm`, RUN_SERIAL (one VM at a time), exit 77 = skipped (qemu-system
# missing, or no VM assets and no archive to make them). TIMEOUT bounds the guest; the test's
# own timeout adds 300 s for a first tools/vm/prepare.sh. MEM: the guest's memory (default 512
# MB; the amd64 guest's writable overlay lives in it). No guest for armhf: nothing is added.
function(mocapi_add_vm_test name)
  cmake_parse_arguments(T "" "TIMEOUT;MEM" "COMMAND;SETUP;LABELS" ${ARGN})
  if(NOT T_COMMAND)
    message(FATAL_ERROR "mocapi_add_vm_test(${name}): COMMAND is required")
  endif()
  if(CMAKE_CROSSCOMPILING)
    set(_arch "${MOCAPI_BOARD_ARCH}")
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    set(_arch amd64)
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
    set(_arch arm64)
  else()
    set(_arch "${CMAKE_SYSTEM_PROCESSOR}")
  endif()
  if(NOT _arch MATCHES "^(amd64|arm64)$")
    return()
  endif()
  set(_vm bash ${PROJECT_SOURCE_DIR}/tools/vm/run.sh --arch ${_arch})
  if(CMAKE_CROSSCOMPILING AND DEFINED MOCAPI_BOARD_target_qemu_cpu)
    list(APPEND _vm --cpu ${MOCAPI_BOARD_target_qemu_cpu})
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  if(T_MEM)
    list(APPEND _vm --mem ${T_MEM})
  endif()
  list(JOIN T_SETUP "," _setup)
  if(_setup)
    list(APPEND _vm --setup ${_setup})
  endif()
  list(POP_FRONT T_COMMAND _cmd)
  set(_cmd_target ${_cmd})
  if(TARGET ${_cmd})
    set(_cmd $<TARGET_FILE:${_cmd}>)
  endif()
  math(EXPR _ctest_timeout "${T_TIMEOUT} + 300")
  add_test(NAME ${name} COMMAND ${_vm} --timeout ${T_TIMEOUT} --bind ${PROJECT_SOURCE_DIR}
    --bind ${CMAKE_BINARY_DIR} -- ${_cmd} ${T_COMMAND})
  set(_labels vm ${T_LABELS})
  if(TARGET ${_cmd_target})
    mocapi_test_programs(TARGETS ${_cmd_target} LABELS ${_labels})
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${_labels}" RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77 TIMEOUT ${_ctest_timeout})
endfunction()

mocapi_add_each_subdirectory()

# test-programs: what the selected tests need (see mocapi_test_programs above).
set(MOCAPI_TEST_PROGRAMS_LABELS "" CACHE STRING
  "test-programs: the programs of tests with a label matching this regex (ctest -L; empty: all)")
set(MOCAPI_TEST_PROGRAMS_EXCLUDE "" CACHE STRING
  "test-programs: leave out tests with a label matching this regex (ctest -LE; empty: none)")
add_custom_target(test-programs)
get_property(_programs GLOBAL PROPERTY MOCAPI_TEST_PROGRAMS)
foreach(entry IN LISTS _programs)
  string(REGEX MATCH "^([^:]+):(.*)$" _m "${entry}")
  set(_t ${CMAKE_MATCH_1})
  string(REPLACE "," ";" _ls "${CMAKE_MATCH_2}")
  set(_in FALSE)
  set(_out FALSE)
  if(NOT MOCAPI_TEST_PROGRAMS_LABELS)
    set(_in TRUE)
  endif()
  foreach(l IN LISTS _ls)
    if(MOCAPI_TEST_PROGRAMS_LABELS AND l MATCHES "${MOCAPI_TEST_PROGRAMS_LABELS}")
      set(_in TRUE)
    endif()
    if(MOCAPI_TEST_PROGRAMS_EXCLUDE AND l MATCHES "${MOCAPI_TEST_PROGRAMS_EXCLUDE}")
      set(_out TRUE)
    endif()
  endforeach()
  if(_in AND NOT _out AND TARGET ${_t})
    add_dependencies(test-programs ${_t})
  endif()
endforeach()
