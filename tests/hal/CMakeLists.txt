# hal against a fake kernel (label hal): what no real driver does on demand.
mocapi_add_test(hal_v4l2 SOURCES test_v4l2_source.cpp test_v4l2_list.cpp fake_v4l2.cpp
  LIBS mocapi_hal mocapi_fw LABELS hal)
if(MOCAPI_HAVE_TURBOJPEG)
  target_link_libraries(hal_v4l2 PRIVATE PkgConfig::MOCAPI_TURBOJPEG)
  target_compile_definitions(hal_v4l2 PRIVATE MOCAPI_HAVE_TURBOJPEG=1)
endif()

# The same backend against the real vivid driver, inside the test VM (label vm; one boot for
# the whole program). Not a host test: it needs the VM's /dev/v4l/by-id/vivid-* nodes.
add_executable(hal_v4l2_vivid test_vivid.cpp ${PROJECT_SOURCE_DIR}/tests/firmware/tiny_take.cpp)
target_include_directories(hal_v4l2_vivid PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
target_link_libraries(hal_v4l2_vivid PRIVATE mocapi_hal mocapi_fw mocapi_test_vivid GTest::gtest GTest::gtest_main
  mocapi_warnings)
if(COMMAND mocapi_add_vm_test)
  mocapi_add_vm_test(hal_v4l2_vivid COMMAND hal_v4l2_vivid SETUP vivid LABELS hal TIMEOUT 240)
endif()
