# mocapi-synth: synthetic stereo takes with ground truth (host-side, double precision).
find_package(PNG REQUIRED)
# MJPEG round trip (--jpeg): libturbojpeg (host: Debian libturbojpeg0-dev; cross: the sysroot's).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG IMPORTED_TARGET libturbojpeg)
if(NOT TURBOJPEG_FOUND)
  message(FATAL_ERROR "libturbojpeg not found: install libturbojpeg0-dev (bash tools/deps.sh), or for a "
                      "cross build remake the sysroot (tools/sysroot/make-sysroot.sh)")
endif()

add_library(mocapi_synth_core STATIC
  src/bvh.cpp src/camera.cpp src/hostile.cpp src/motion.cpp src/render.cpp src/scene.cpp src/take.cpp)
target_include_directories(mocapi_synth_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mocapi_synth_core PUBLIC mocapi_fw PNG::PNG PRIVATE mocapi_warnings)
target_link_libraries(mocapi_synth_core PRIVATE PkgConfig::TURBOJPEG)
# Shipped backgrounds/ and motions/ are found through the source tree.
target_compile_definitions(mocapi_synth_core PUBLIC MOCAPI_SYNTH_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(mocapi-synth src/main.cpp)
target_link_libraries(mocapi-synth PRIVATE mocapi_synth_core mocapi::cli11 mocapi_warnings)
