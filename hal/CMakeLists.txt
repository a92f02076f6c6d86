# mocapi_hal: the only code that touches the OS. Small interfaces in include/hal,
# Linux implementations and test fakes in src/.
file(GLOB MOCAPI_HAL_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mocapi_hal STATIC ${MOCAPI_HAL_SRC})
target_include_directories(mocapi_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocapi_hal PRIVATE mocapi_warnings)

# An optional part of hal found with pkg-config, switched by the cache option OPTION (AUTO, ON
# = required, OFF). mocapi_hal_find_optional looks for MODULE unless OPTION is OFF and sets FOUND
# to whether it is to be used (pkg-config's PREFIX_FOUND is cached, so it may hold an earlier
# configure's answer; PREFIX_VERSION, target PkgConfig::PREFIX); mocapi_hal_optional_result then fails
# the configure when OPTION is ON and VALUE is 0, defines NAME=VALUE for SOURCE, passes NAME to
# the parent directory and logs FOUND_MESSAGE or MISSING_MESSAGE. A macro, so that what
# pkg_check_modules sets stays in this directory's scope.
macro(mocapi_hal_find_optional option doc prefix module found)
  set(${option} "AUTO" CACHE STRING "${doc}: AUTO, ON (required) or OFF")
  set_property(CACHE ${option} PROPERTY STRINGS AUTO ON OFF)
  set(${found} FALSE)
  if(NOT ${option} STREQUAL "OFF")
    find_package(PkgConfig QUIET)
    if(PkgConfig_FOUND)
      pkg_check_modules(${prefix} QUIET IMPORTED_TARGET ${module})
    endif()
    if(${prefix}_FOUND)
      set(${found} TRUE)
    endif()
  endif()
endmacro()
macro(mocapi_hal_optional_result option name source fatal_message found_message missing_message)
  if(${option} STREQUAL "ON" AND ${name} EQUAL 0)
    message(FATAL_ERROR "${fatal_message}")
  endif()
  set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/${source} APPEND PROPERTY COMPILE_DEFINITIONS
    ${name}=${${name}})
  set(${name} ${${name}} PARENT_SCOPE)
  if(${name})
    message(STATUS "${found_message}")
  else()
    message(STATUS "${missing_message}")
  endif()
endmacro()

# GPIO lines (src/gpio.cpp) through libgpiod, found with pkg-config: 1.x (Debian 12, Raspberry
# Pi OS bookworm) and 2.x have different APIs, so the major version picks the code path
# (MOCAPI_GPIOD_API 1 or 2). Without it (or with -DMOCAPI_GPIOD=OFF) MOCAPI_GPIOD_API is 0 and
# opening a line fails with "built without libgpiod"; the in-process "fake" chip still works.
set(MOCAPI_GPIOD_API 0)
mocapi_hal_find_optional(MOCAPI_GPIOD "Use libgpiod for hal GPIO lines" MOCAPI_LIBGPIOD libgpiod _gpiod_found)
if(_gpiod_found)
  string(REGEX MATCH "^[0-9]+" _gpiod_major "${MOCAPI_LIBGPIOD_VERSION}")
  if(_gpiod_major EQUAL 1 OR _gpiod_major EQUAL 2)
    set(MOCAPI_GPIOD_API ${_gpiod_major})
    target_link_libraries(mocapi_hal PRIVATE PkgConfig::MOCAPI_LIBGPIOD)
  else()
    message(WARNING "libgpiod ${MOCAPI_LIBGPIOD_VERSION}: unknown major version, GPIO disabled")
  endif()
endif()
mocapi_hal_optional_result(MOCAPI_GPIOD MOCAPI_GPIOD_API gpio.cpp
  "MOCAPI_GPIOD=ON but libgpiod 1.x or 2.x was not found by pkg-config (install libgpiod-dev)"
  "hal GPIO: libgpiod ${MOCAPI_LIBGPIOD_VERSION} (API ${MOCAPI_GPIOD_API})"
  "hal GPIO: built without libgpiod (install libgpiod-dev for GPIO lines)")

# libcamera cameras (src/libcamera_source.cpp): an optional part, built when pkg-config finds
# libcamera (Debian 12's 0.0.3, the Raspberry Pi fork); the source guards API differences with
# <libcamera/version.h>. Without it (or -DMOCAPI_LIBCAMERA=OFF) makeLibcameraSource() says
# "built without libcamera".
set(MOCAPI_HAVE_LIBCAMERA 0)
mocapi_hal_find_optional(MOCAPI_LIBCAMERA "Build the libcamera frame source" MOCAPI_LIBCAMERA_PC libcamera
  _libcamera_found)
if(_libcamera_found)
  set(MOCAPI_HAVE_LIBCAMERA 1)
  target_link_libraries(mocapi_hal PRIVATE PkgConfig::MOCAPI_LIBCAMERA_PC)
endif()
mocapi_hal_optional_result(MOCAPI_LIBCAMERA MOCAPI_HAVE_LIBCAMERA libcamera_source.cpp
  "MOCAPI_LIBCAMERA=ON but pkg-config found no libcamera (install libcamera-dev)"
  "hal libcamera source: libcamera ${MOCAPI_LIBCAMERA_PC_VERSION}"
  "hal libcamera source: built without libcamera (install libcamera-dev)")

# MJPEG cameras: libjpeg-turbo (host: Debian libturbojpeg0-dev; cross: the sysroot's, see
# tools/sysroot/). Optional: without it the V4L2 backend refuses MJPEG with a clear message.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(MOCAPI_TURBOJPEG IMPORTED_TARGET GLOBAL libturbojpeg)
endif()
if(MOCAPI_TURBOJPEG_FOUND)
  target_link_libraries(mocapi_hal PRIVATE PkgConfig::MOCAPI_TURBOJPEG)
  target_compile_definitions(mocapi_hal PRIVATE MOCAPI_HAVE_TURBOJPEG=1)
  set(MOCAPI_HAVE_TURBOJPEG ON CACHE INTERNAL "hal decodes MJPEG")
else()
  message(STATUS "libturbojpeg not found: the V4L2 backend will refuse MJPEG cameras")
  set(MOCAPI_HAVE_TURBOJPEG OFF CACHE INTERNAL "hal decodes MJPEG")
endif()

# hal::WebServer (web_server.hpp) for `mocapi bridge`: civetweb (Debian libcivetweb-dev).
# Optional: where it is absent (cross sysroots by default) the bridge is left out.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h)
find_library(CIVETWEB_LIBRARY civetweb)
if(CIVETWEB_INCLUDE_DIR AND CIVETWEB_LIBRARY)
  find_package(Threads REQUIRED)
  target_include_directories(mocapi_hal PRIVATE ${CIVETWEB_INCLUDE_DIR})
  target_link_libraries(mocapi_hal PRIVATE ${CIVETWEB_LIBRARY} Threads::Threads)
  target_compile_definitions(mocapi_hal PUBLIC MOCAPI_HAVE_WEB_SERVER=1)
  set(MOCAPI_HAVE_WEB_SERVER ON CACHE INTERNAL "civetweb found: mocapi bridge is built")
else()
  message(STATUS "civetweb not found (libcivetweb-dev): mocapi bridge is not built")
  set(MOCAPI_HAVE_WEB_SERVER OFF CACHE INTERNAL "civetweb found: mocapi bridge is built")
endif()
