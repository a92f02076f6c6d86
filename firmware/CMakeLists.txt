# mocapi_fw wires dsp and hal together; mocapi is the board program.
file(GLOB_RECURSE MOCAPI_FW_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER MOCAPI_FW_SRC EXCLUDE REGEX "/main\\.cpp$")
add_library(mocapi_fw STATIC ${MOCAPI_FW_SRC})
target_include_directories(mocapi_fw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mocapi_fw PUBLIC mocapi_dsp mocapi_hal PRIVATE mocapi_warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(mocapi ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  target_link_libraries(mocapi PRIVATE mocapi_fw mocapi_warnings)
endif()
