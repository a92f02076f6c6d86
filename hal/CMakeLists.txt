# mocapi_hal: the only code that touches the OS. Small interfaces in include/hal,
# Linux implementations and test fakes in src/.
file(GLOB MOCAPI_HAL_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mocapi_hal STATIC ${MOCAPI_HAL_SRC})
target_include_directories(mocapi_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocapi_hal PRIVATE mocapi_warnings)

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
