# The build checks live in tools/checks/ (scripts + registration). Cross presets
# build with MOCAPI_BUILD_TOOLS=OFF, which skips tools/ entirely, so pull the
# checks in from here in that case; they run host-side binutils-for-the-target
# (CMAKE_NM / CMAKE_OBJDUMP of the cross toolchain), never the emulator.
if(NOT MOCAPI_BUILD_TOOLS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/checks ${CMAKE_BINARY_DIR}/tools/checks)
endif()
