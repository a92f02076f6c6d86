# The test VM's own smoke test (tools/vm/README.md): vivid, gpio-sim and vimc are there and
# behave as documented, in the guest of this build's architecture.
add_executable(vm_smoke test_vm_smoke.cpp)
target_link_libraries(vm_smoke PRIVATE GTest::gtest GTest::gtest_main mocapi_warnings)
mocapi_add_vm_test(vm_smoke COMMAND vm_smoke SETUP vivid gpio-sim vimc TIMEOUT 240)
