# mocapi_test_support: helpers the test programs share (#include "support/NAME.hpp"):
# child processes with a deadline, temporary paths, the BT.601 colour reference and the
# look-at pinhole camera, result tables behind MOCAPI_TEST_REPORT. Host-side test code only: it may use the OS and real numbers.
add_library(mocapi_test_support STATIC process.cpp temp_dir.cpp colour.cpp look_at.cpp report.cpp)
target_include_directories(mocapi_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(mocapi_test_support PRIVATE mocapi_warnings)

mocapi_add_test(support_helpers SOURCES test_support.cpp LABELS firmware)
