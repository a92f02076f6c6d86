# Board and toolchain wiring (tools/cmake/MocapiBoard.cmake, tools/cross/): runs on the target,
# i.e. under qemu-user in cross builds, and natively on the Pi.
mocapi_add_test(board_target SOURCES test_board.cpp LIBS mocapi::board LABELS board)
if(DEFINED MOCAPI_BOARD_target_cpu_part)
  # The core the board.conf names must be the one executing the tests (qemu -cpu, or the Pi).
  target_compile_definitions(board_target PRIVATE MOCAPI_TEST_CPU_PART=${MOCAPI_BOARD_target_cpu_part})
endif()

# The dsp library really is target code built with the board's flags, seen by the
# toolchain's own binutils (CMAKE_OBJDUMP / CMAKE_NM / CMAKE_READELF: cross ones when cross).
add_test(NAME board_dsp_binutils
  COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DNM=${CMAKE_NM} -DREADELF=${CMAKE_READELF}
    -DLIB=$<TARGET_FILE:mocapi_dsp> -DARCH=${MOCAPI_COMPILER_ARCH} -DBOARD=${MOCAPI_BOARD}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_binutils.cmake)
set_tests_properties(board_dsp_binutils PROPERTIES LABELS "board;checks" TIMEOUT 120)
