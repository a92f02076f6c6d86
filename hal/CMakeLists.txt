# mocapi_hal: the only code that touches the OS. Small interfaces in include/hal,
# Linux implementations and test fakes in src/.
file(GLOB MOCAPI_HAL_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mocapi_hal STATIC ${MOCAPI_HAL_SRC})
target_include_directories(mocapi_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocapi_hal PRIVATE mocapi_warnings)
