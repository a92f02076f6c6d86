# mocapi_fw wires dsp and hal together; mocapi is the board program.
file(GLOB_RECURSE MOCAPI_FW_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER MOCAPI_FW_SRC EXCLUDE REGEX "/main\\.cpp$")

# Overlay pictures need libpng (host: Debian libpng-dev; cross: the sysroot's).
find_package(PNG QUIET)
if(NOT PNG_FOUND)
  list(FILTER MOCAPI_FW_SRC EXCLUDE REGEX "/pictures/overlay\\.cpp$")
  list(FILTER MOCAPI_FW_SRC EXCLUDE REGEX "/colours/png\\.cpp$")
endif()

# mocapi_model: the stereo camera model in real numbers (calib/calib_model: DLT and radial
# distortion; calib/camera_q: the dsp::CameraQ made from it once), shared by calibration, the
# scene synthesizer and the tests, which link it (with mocapi_track) without the rest of the
# firmware. Host-side and load-time code: real numbers, no OS.
set(MOCAPI_MODEL_SRC ${CMAKE_CURRENT_SOURCE_DIR}/src/calib/calib_model.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/calib/camera_q.cpp)
list(REMOVE_ITEM MOCAPI_FW_SRC ${MOCAPI_MODEL_SRC})
add_library(mocapi_model STATIC ${MOCAPI_MODEL_SRC})
target_include_directories(mocapi_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mocapi_model PUBLIC mocapi_track PRIVATE mocapi_warnings)

add_library(mocapi_fw STATIC ${MOCAPI_FW_SRC})
target_include_directories(mocapi_fw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# include/mocapi/packet.h: the dependency-free C99 decoder of the wire protocol (PROTOCOL.md).
add_library(mocapi_packet INTERFACE)
target_include_directories(mocapi_packet INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocapi_fw PUBLIC mocapi_packet)
target_link_libraries(mocapi_fw PUBLIC mocapi_dsp mocapi_track mocapi_model mocapi_hal PRIVATE mocapi_warnings)
# The two detection threads of app/detect_pair.hpp (and the live path's capture threads).
find_package(Threads REQUIRED)
target_link_libraries(mocapi_fw PUBLIC Threads::Threads)
if(PNG_FOUND)
  target_link_libraries(mocapi_fw PUBLIC PNG::PNG)
  target_compile_definitions(mocapi_fw PUBLIC MOCAPI_HAVE_PNG=1)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(mocapi ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  target_link_libraries(mocapi PRIVATE mocapi_fw mocapi_warnings)
  target_compile_definitions(mocapi PRIVATE MOCAPI_VERSION="${PROJECT_VERSION}")
  # board.conf next to the board program (see tools/cmake/MocapiBoard.cmake).
  if(MOCAPI_BOARD_CONF)
    add_custom_command(TARGET mocapi POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E copy_if_different "${MOCAPI_BOARD_CONF}" "$<TARGET_FILE_DIR:mocapi>/board.conf"
      VERBATIM)
  endif()
endif()

# CLI11 (header-only, libcli11-dev) for the command line of mocapi and its subcommands.
if(TARGET mocapi::cli11)
  target_link_libraries(mocapi_fw PRIVATE mocapi::cli11)
  if(TARGET mocapi)
    target_link_libraries(mocapi PRIVATE mocapi::cli11)
  endif()
endif()

# Eigen (header-only) for the host-side calibration fit in src/calib (private: no Eigen in headers).
if(TARGET mocapi::eigen)
  target_link_libraries(mocapi_fw PRIVATE mocapi::eigen)
else()
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  target_link_libraries(mocapi_fw PRIVATE Eigen3::Eigen)
endif()
