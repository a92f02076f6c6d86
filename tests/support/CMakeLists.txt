# mocapi_test_support: helpers the test programs share (#include "support/NAME.hpp"):
# child processes with a deadline, temporary paths, whole-file reads and writes, the BT.601 colour reference and the
# look-at pinhole camera, result tables behind MOCAPI_TEST_REPORT, pseudo-terminal pairs, the notification socket mocapi writes to. Host-side test code only: it may use the OS and real numbers.
add_library(mocapi_test_support STATIC process.cpp temp_dir.cpp files.cpp colour.cpp look_at.cpp report.cpp
  pty.cpp thread_allocs.cpp notify_socket.cpp)
target_include_directories(mocapi_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(mocapi_test_support PUBLIC util PRIVATE mocapi_warnings)

# main() for the programs of mocapi_add_test: exit code 77 when every selected test skipped.
add_library(mocapi_gtest_main STATIC gtest_main.cpp)
target_link_libraries(mocapi_gtest_main PUBLIC GTest::gtest PRIVATE mocapi_test_support mocapi_warnings)
# ... and its exit codes on planted outcomes, a set-up failure among them.
add_executable(gtest_main_probe gtest_main_probe.cpp)
target_link_libraries(gtest_main_probe PRIVATE mocapi_gtest_main mocapi_test_support mocapi_warnings)
mocapi_test_programs(TARGETS gtest_main_probe LABELS checks)
add_test(NAME support_gtest_main_exit_codes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_gtest_main.sh
  ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:gtest_main_probe>)
set_tests_properties(support_gtest_main_exit_codes PROPERTIES LABELS checks TIMEOUT 60)

mocapi_add_test(support_helpers SOURCES test_support.cpp LABELS firmware)

# The vivid helpers of the VM tests (the output node fed by mmap streaming, Y4M frames as YUYV):
# a library of their own, as they read takes through the firmware's Y4M reader.
add_library(mocapi_test_vivid STATIC vivid.cpp)
target_link_libraries(mocapi_test_vivid PUBLIC mocapi_test_support mocapi_fw PRIVATE mocapi_warnings)

# Rendered and calibrated synthetic takes (tools/synth, then the firmware's calibration).
if(TARGET mocapi_synth_core)
  add_library(mocapi_test_takes STATIC synth_take.cpp)
  target_link_libraries(mocapi_test_takes PUBLIC mocapi_test_support mocapi_synth_core mocapi_fw
    PRIVATE mocapi_warnings)
endif()
