# Board selection (boards/README.md). Included from the top CMakeLists.txt before any target.
#
# Reads boards/${MOCAPI_BOARD}/board.conf at configure time and provides:
#   MOCAPI_BOARD_DIR        absolute path of the board folder (source tree)
#   MOCAPI_BOARD_CONF       absolute path of its board.conf
#   MOCAPI_BOARD_ARCH       arm64 | armhf | host
#   MOCAPI_BOARD_CPU_FLAGS  compiler flags (a list), applied to every target of the tree (dsp
#                           also names them explicitly); the whole program is tuned for one CPU
#   MOCAPI_BOARD_<section>_<key>  every value of board.conf, e.g. MOCAPI_BOARD_video_fps
#   mocapi::board           INTERFACE target with compile definitions MOCAPI_BOARD_NAME="rpi4",
#                           MOCAPI_BOARD_DIR="/abs/boards/rpi4", MOCAPI_BOARD_CONF=".../board.conf"
#   MOCAPI_TARGET_EMULATOR, mocapi::target_emulator  shell prefix to run a target program from a
#                           test ("qemu-aarch64 -L ... -cpu cortex-a72" in cross builds, "" natively)
#   ${CMAKE_BINARY_DIR}/board.conf  a copy of the board's file (firmware/CMakeLists.txt also
#                           copies it next to the `mocapi` program after each build).
# Fails at configure time on an unknown board, a malformed board.conf, a board whose
# architecture differs from what the compiler targets, or CPU flags the compiler rejects.
include_guard(GLOBAL)
include(CheckCXXSourceCompiles)
include(CMakePushCheckState)

set(MOCAPI_BOARDS_DIR "${PROJECT_SOURCE_DIR}/boards")

# mocapi_read_board_conf(FILE PREFIX): parses the INI-like format of boards/README.md into
# ${PREFIX}<section>_<key> variables in the caller's scope; ${PREFIX}KEYS lists the names.
function(mocapi_read_board_conf file prefix)
  file(READ "${file}" text)
  # Keep ';' literal: CMake would split lists on it (values must not contain it anyway).
  string(REPLACE ";" "\\;" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(section "")
  set(keys "")
  set(n 0)
  foreach(line IN LISTS lines)
    math(EXPR n "${n} + 1")
    string(STRIP "${line}" line)
    if(line STREQUAL "" OR line MATCHES "^#")
      continue()
    elseif(line MATCHES "^\\[([a-z0-9][a-z0-9._-]*)\\]$")
      set(section "${CMAKE_MATCH_1}")
    elseif(line MATCHES "^([a-z0-9_]+)[ \t]*=[ \t]*(.*)$")
      set(key "${CMAKE_MATCH_1}")
      set(value "${CMAKE_MATCH_2}")
      if(section STREQUAL "")
        message(FATAL_ERROR "${file}:${n}: key '${key}' outside of a [section]")
      endif()
      if("${section}_${key}" IN_LIST keys)
        message(FATAL_ERROR "${file}:${n}: duplicate key '${key}' in [${section}]")
      endif()
      list(APPEND keys "${section}_${key}")
      set(${prefix}${section}_${key} "${value}" PARENT_SCOPE)
    else()
      message(FATAL_ERROR "${file}:${n}: cannot parse '${line}' (expected [section] or key = value)")
    endif()
  endforeach()
  set(${prefix}KEYS "${keys}" PARENT_SCOPE)
endfunction()

# Known boards: every folder with a board.conf.
file(GLOB _mocapi_confs RELATIVE "${MOCAPI_BOARDS_DIR}" CONFIGURE_DEPENDS "${MOCAPI_BOARDS_DIR}/*/board.conf")
set(MOCAPI_KNOWN_BOARDS "")
foreach(_c IN LISTS _mocapi_confs)
  get_filename_component(_b "${_c}" DIRECTORY)
  list(APPEND MOCAPI_KNOWN_BOARDS "${_b}")
endforeach()
set_property(CACHE MOCAPI_BOARD PROPERTY STRINGS ${MOCAPI_KNOWN_BOARDS})
string(REPLACE ";" ", " _mocapi_known "${MOCAPI_KNOWN_BOARDS}")
if(NOT MOCAPI_BOARD IN_LIST MOCAPI_KNOWN_BOARDS)
  message(FATAL_ERROR "Unknown board MOCAPI_BOARD='${MOCAPI_BOARD}': no ${MOCAPI_BOARDS_DIR}/${MOCAPI_BOARD}/board.conf. "
    "Known boards: ${_mocapi_known}. Pick one with a preset (cmake --preset rpi4) or -DMOCAPI_BOARD=<board>.")
endif()

set(MOCAPI_BOARD_DIR "${MOCAPI_BOARDS_DIR}/${MOCAPI_BOARD}")
set(MOCAPI_BOARD_CONF "${MOCAPI_BOARD_DIR}/board.conf")
mocapi_read_board_conf("${MOCAPI_BOARD_CONF}" MOCAPI_BOARD_)
foreach(_k target_arch target_triple target_cpu_flags)
  if(NOT DEFINED MOCAPI_BOARD_${_k})
    string(REPLACE "_" "] " _shown "[${_k}")
    message(FATAL_ERROR "${MOCAPI_BOARD_CONF}: missing required key ${_shown}")
  endif()
endforeach()
set(MOCAPI_BOARD_ARCH "${MOCAPI_BOARD_target_arch}")
if(NOT MOCAPI_BOARD_ARCH MATCHES "^(arm64|armhf|host)$")
  message(FATAL_ERROR "${MOCAPI_BOARD_CONF}: [target] arch = '${MOCAPI_BOARD_ARCH}' (expected arm64, armhf or host)")
endif()
separate_arguments(MOCAPI_BOARD_CPU_FLAGS UNIX_COMMAND "${MOCAPI_BOARD_target_cpu_flags}")

# What does the compiler really produce? `-dumpmachine` prints its target triple; it also
# catches a 32-bit userland on a 64-bit kernel, where CMAKE_SYSTEM_PROCESSOR says aarch64.
execute_process(COMMAND ${CMAKE_CXX_COMPILER} -dumpmachine
  OUTPUT_VARIABLE MOCAPI_COMPILER_TRIPLE OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  set(MOCAPI_COMPILER_TRIPLE "unknown")
endif()
if(MOCAPI_COMPILER_TRIPLE MATCHES "^(aarch64|arm64)")
  set(MOCAPI_COMPILER_ARCH arm64)
elseif(MOCAPI_COMPILER_TRIPLE MATCHES "^arm.*hf$")
  set(MOCAPI_COMPILER_ARCH armhf)
elseif(MOCAPI_COMPILER_TRIPLE MATCHES "^(x86_64|amd64)")
  set(MOCAPI_COMPILER_ARCH amd64)
else()
  set(MOCAPI_COMPILER_ARCH "${MOCAPI_COMPILER_TRIPLE}")
endif()
if(NOT MOCAPI_BOARD_ARCH STREQUAL "host" AND NOT MOCAPI_BOARD_ARCH STREQUAL MOCAPI_COMPILER_ARCH)
  if(MOCAPI_BOARD_ARCH STREQUAL "arm64")
    set(_hint "tools/cross/aarch64-linux-gnu.cmake")
  else()
    set(_hint "tools/cross/arm-linux-gnueabihf.cmake")
  endif()
  message(FATAL_ERROR "Board '${MOCAPI_BOARD}' is ${MOCAPI_BOARD_ARCH} (${MOCAPI_BOARD_target_triple}) but the C++ compiler "
    "${CMAKE_CXX_COMPILER} targets ${MOCAPI_COMPILER_TRIPLE}. Use the board's preset (cmake --preset ${MOCAPI_BOARD}) "
    "or -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/${_hint} in a fresh build folder, or build natively on the board.")
endif()

if(MOCAPI_BOARD_CPU_FLAGS)
  cmake_push_check_state(RESET)
  set(CMAKE_REQUIRED_FLAGS "${MOCAPI_BOARD_target_cpu_flags}")
  set(CMAKE_REQUIRED_QUIET ON)
  check_cxx_source_compiles("int main() { return 0; }" MOCAPI_BOARD_CPU_FLAGS_OK_${MOCAPI_BOARD})
  cmake_pop_check_state()
  if(NOT MOCAPI_BOARD_CPU_FLAGS_OK_${MOCAPI_BOARD})
    message(FATAL_ERROR "${MOCAPI_BOARD_CONF}: the compiler ${CMAKE_CXX_COMPILER} rejects cpu_flags '${MOCAPI_BOARD_target_cpu_flags}'")
  endif()
  add_compile_options(${MOCAPI_BOARD_CPU_FLAGS})
endif()

# Under qemu-user, emulate the board's own core so an instruction it lacks traps in the tests.
if(CMAKE_CROSSCOMPILING_EMULATOR AND DEFINED MOCAPI_BOARD_target_qemu_cpu)
  list(GET CMAKE_CROSSCOMPILING_EMULATOR 0 _emu)
  if(_emu MATCHES "qemu-[^/]*$" AND NOT "-cpu" IN_LIST CMAKE_CROSSCOMPILING_EMULATOR)
    list(APPEND CMAKE_CROSSCOMPILING_EMULATOR -cpu "${MOCAPI_BOARD_target_qemu_cpu}")
  endif()
endif()

# Tests that start a target program themselves (std::system, posix_spawn) must go through the
# emulator in cross builds: there is no binfmt_misc here, so the host kernel cannot exec ARM.
# MOCAPI_TARGET_EMULATOR is a shell command prefix ("" natively); mocapi::target_emulator carries
# it as the compile definition MOCAPI_TARGET_EMULATOR, e.g. run `MOCAPI_TARGET_EMULATOR " 'prog' args"`.
set(MOCAPI_TARGET_EMULATOR "")
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " MOCAPI_TARGET_EMULATOR)
endif()
add_library(mocapi_target_emulator INTERFACE)
add_library(mocapi::target_emulator ALIAS mocapi_target_emulator)
target_compile_definitions(mocapi_target_emulator INTERFACE MOCAPI_TARGET_EMULATOR="${MOCAPI_TARGET_EMULATOR}")

add_library(mocapi_board INTERFACE)
add_library(mocapi::board ALIAS mocapi_board)
target_compile_definitions(mocapi_board INTERFACE
  MOCAPI_BOARD_NAME="${MOCAPI_BOARD}" MOCAPI_BOARD_DIR="${MOCAPI_BOARD_DIR}" MOCAPI_BOARD_CONF="${MOCAPI_BOARD_CONF}")
configure_file("${MOCAPI_BOARD_CONF}" "${CMAKE_BINARY_DIR}/board.conf" COPYONLY)

# board.conf next to the board program: firmware/CMakeLists.txt adds that POST_BUILD copy
# itself (add_custom_command(TARGET) must run in the directory that defines `mocapi`).

set(_sysroot_shown "")
if(MOCAPI_SYSROOT_USED)
  set(_sysroot_shown ", sysroot: ${MOCAPI_SYSROOT_USED}")
endif()
set(_emu_shown "none")
if(CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _emu_shown)
endif()
message(STATUS "mocapi board: ${MOCAPI_BOARD} (${MOCAPI_BOARD_ARCH}; compiler targets ${MOCAPI_COMPILER_TRIPLE}), "
  "cpu flags: '${MOCAPI_BOARD_target_cpu_flags}', emulator: ${_emu_shown}${_sysroot_shown}")
