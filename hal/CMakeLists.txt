# mocapi_hal: the only code that touches the OS. Small interfaces in include/hal,
# Linux implementations and test fakes in src/.
file(GLOB MOCAPI_HAL_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mocapi_hal STATIC ${MOCAPI_HAL_SRC})
target_include_directories(mocapi_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocapi_hal PRIVATE mocapi_warnings)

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
