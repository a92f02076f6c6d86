# mocapi — low-cost optical motion capture for Raspberry-Pi-class boards.
#
# Target graph (enforced by the target links here; dsp's side also by tools/checks):
#   mocapi_dsp   <- nothing in the tree, no OS headers, integer only (image to blobs)
#   mocapi_track <- mocapi_dsp, under the same rules (blobs to poses: geometry, the tracker)
#   mocapi_hal   <- OS only (V4L2, libcamera, libgpiod, termios, sockets, clocks)
#   mocapi_fw    <- mocapi_dsp, mocapi_track, mocapi_hal   (firmware library)
#   mocapi       <- mocapi_fw                   (the board program)
#   tools/*      <- mocapi_dsp (and others as needed), host-side
cmake_minimum_required(VERSION 3.25)
project(mocapi VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(MOCAPI_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MOCAPI_BUILD_TOOLS "Build host-side tools (synthesizer, benchmarks)" ON)
option(MOCAPI_BUILD_BENCHMARKS "Build Google Benchmark targets (host only)" ON)
set(MOCAPI_BOARD "host-sim" CACHE STRING "Board folder under boards/ (rpi4, rpi5, rpi-zero2w, rpi3-armhf, host-sim)")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake)
include(MocapiBoard)      # reads boards/${MOCAPI_BOARD}/board.conf: CPU flags, devices, roles
include(MocapiWarnings)
include(MocapiThirdParty) # mocapi::cli11, mocapi::eigen (header-only, cross-safe)
include(MocapiSubdirs)    # mocapi_add_each_subdirectory (tests/, tools/)

add_subdirectory(dsp)
add_subdirectory(hal)
add_subdirectory(firmware)
if(MOCAPI_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(MOCAPI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(MocapiInstall)
