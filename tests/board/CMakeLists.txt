# Board and toolchain wiring (tools/cmake/MocapiBoard.cmake, tools/cross/): runs on the target,
# i.e. under qemu-user in cross builds, and natively on the Pi.
mocapi_add_test(board_target SOURCES test_board.cpp LIBS mocapi::board mocapi_fw LABELS board)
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
mocapi_test_programs(TARGETS mocapi_dsp LABELS board checks)
set_tests_properties(board_dsp_binutils PROPERTIES LABELS "board;checks" TIMEOUT 120)

# Replay is bit-exact across architectures: a cross build replays the take the host build
# rendered, calibrated and replayed (tools/test.sh passes -DMOCAPI_REPLAY_REFERENCE=DIR, holding
# take/ and host.csv) and must write the same bytes on the target.
set(MOCAPI_REPLAY_REFERENCE "" CACHE PATH "Directory with take/ and the host's host.csv to replay on the target")
if(MOCAPI_REPLAY_REFERENCE)
  set(_replay_out ${CMAKE_CURRENT_BINARY_DIR}/replay_target.csv)
  add_test(NAME board_replay_target
    COMMAND mocapi replay ${MOCAPI_REPLAY_REFERENCE}/take --csv ${_replay_out} --no-progress)
  mocapi_test_programs(TARGETS mocapi LABELS board)
  set_tests_properties(board_replay_target PROPERTIES LABELS board FIXTURES_SETUP replay_bytes TIMEOUT 300)
  add_test(NAME board_replay_same_bytes_as_host
    COMMAND ${CMAKE_COMMAND} -E compare_files ${_replay_out} ${MOCAPI_REPLAY_REFERENCE}/host.csv)
  set_tests_properties(board_replay_same_bytes_as_host PROPERTIES LABELS board FIXTURES_REQUIRED replay_bytes)
endif()
