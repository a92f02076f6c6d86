# mocapi-bench-opencv: mocapi's detection and OpenCV doing the same steps, side by side
# in one process on the same frames (README.md here). Host only, and only when OpenCV is
# installed (Debian libopencv-dev, a development dependency: tools/deps.sh host). OpenCV
# is linked into this tool alone, never into mocapi_dsp, mocapi_fw or mocapi.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
find_package(OpenCV QUIET COMPONENTS core imgproc)
if(NOT OpenCV_FOUND)
  message(STATUS "tools/bench: OpenCV not found (apt install libopencv-dev); mocapi-bench-opencv skipped")
  return()
endif()
add_executable(mocapi-bench-opencv bench_opencv.cpp)
target_include_directories(mocapi-bench-opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mocapi-bench-opencv PRIVATE mocapi_fw ${OpenCV_LIBS} mocapi::cli11 mocapi_warnings)
