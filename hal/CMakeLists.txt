# mocapi_hal: the only code that touches the OS. Small interfaces in include/hal,
# Linux implementations and test fakes in src/.
file(GLOB MOCAPI_HAL_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mocapi_hal STATIC ${MOCAPI_HAL_SRC})
target_include_directories(mocapi_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocapi_hal PRIVATE mocapi_warnings)

# GPIO lines (src/gpio.cpp) through libgpiod, found with pkg-config: 1.x (Debian 12, Raspberry
# Pi OS bookworm) and 2.x have different APIs, so the major version picks the code path
# (MOCAPI_GPIOD_API 1 or 2). Without it (or with -DMOCAPI_GPIOD=OFF) MOCAPI_GPIOD_API is 0 and
# opening a line fails with "built without libgpiod"; the in-process "fake" chip still works.
set(MOCAPI_GPIOD "AUTO" CACHE STRING "Use libgpiod for hal GPIO lines: AUTO, ON (required) or OFF")
set_property(CACHE MOCAPI_GPIOD PROPERTY STRINGS AUTO ON OFF)
set(MOCAPI_GPIOD_API 0)
if(NOT MOCAPI_GPIOD STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(MOCAPI_LIBGPIOD QUIET IMPORTED_TARGET libgpiod)
  endif()
  if(MOCAPI_LIBGPIOD_FOUND)
    string(REGEX MATCH "^[0-9]+" _gpiod_major "${MOCAPI_LIBGPIOD_VERSION}")
    if(_gpiod_major EQUAL 1 OR _gpiod_major EQUAL 2)
      set(MOCAPI_GPIOD_API ${_gpiod_major})
      target_link_libraries(mocapi_hal PRIVATE PkgConfig::MOCAPI_LIBGPIOD)
    else()
      message(WARNING "libgpiod ${MOCAPI_LIBGPIOD_VERSION}: unknown major version, GPIO disabled")
    endif()
  endif()
  if(MOCAPI_GPIOD STREQUAL "ON" AND MOCAPI_GPIOD_API EQUAL 0)
    message(FATAL_ERROR "MOCAPI_GPIOD=ON but libgpiod 1.x or 2.x was not found by pkg-config (install libgpiod-dev)")
  endif()
endif()
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/gpio.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  MOCAPI_GPIOD_API=${MOCAPI_GPIOD_API})
set(MOCAPI_GPIOD_API ${MOCAPI_GPIOD_API} PARENT_SCOPE)
if(MOCAPI_GPIOD_API)
  message(STATUS "hal GPIO: libgpiod ${MOCAPI_LIBGPIOD_VERSION} (API ${MOCAPI_GPIOD_API})")
else()
  message(STATUS "hal GPIO: built without libgpiod (install libgpiod-dev for GPIO lines)")
endif()

# libcamera cameras (src/libcamera_source.cpp): an optional part, built when pkg-config finds
# libcamera (Debian 12's 0.0.3, the Raspberry Pi fork); the source guards API differences with
# <libcamera/version.h>. Without it (or -DMOCAPI_LIBCAMERA=OFF) makeLibcameraSource() says
# "built without libcamera".
set(MOCAPI_LIBCAMERA "AUTO" CACHE STRING "Build the libcamera frame source: AUTO, ON (required) or OFF")
set_property(CACHE MOCAPI_LIBCAMERA PROPERTY STRINGS AUTO ON OFF)
set(MOCAPI_HAVE_LIBCAMERA 0)
if(NOT MOCAPI_LIBCAMERA STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(MOCAPI_LIBCAMERA_PC QUIET IMPORTED_TARGET libcamera)
  endif()
  if(MOCAPI_LIBCAMERA_PC_FOUND)
    set(MOCAPI_HAVE_LIBCAMERA 1)
    target_link_libraries(mocapi_hal PRIVATE PkgConfig::MOCAPI_LIBCAMERA_PC)
  elseif(MOCAPI_LIBCAMERA STREQUAL "ON")
    message(FATAL_ERROR "MOCAPI_LIBCAMERA=ON but pkg-config found no libcamera (install libcamera-dev)")
  endif()
endif()
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/libcamera_source.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  MOCAPI_HAVE_LIBCAMERA=${MOCAPI_HAVE_LIBCAMERA})
set(MOCAPI_HAVE_LIBCAMERA ${MOCAPI_HAVE_LIBCAMERA} PARENT_SCOPE)
if(MOCAPI_HAVE_LIBCAMERA)
  message(STATUS "hal libcamera source: libcamera ${MOCAPI_LIBCAMERA_PC_VERSION}")
else()
  message(STATUS "hal libcamera source: built without libcamera (install libcamera-dev)")
endif()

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
