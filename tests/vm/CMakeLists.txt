# The test VM's own smoke test (tools/vm/README.md): vivid, gpio-sim and vimc are there and
# behave as documented, in the guest of this build's architecture.
add_executable(vm_smoke test_vm_smoke.cpp)
target_link_libraries(vm_smoke PRIVATE GTest::gtest GTest::gtest_main mocapi_warnings)
mocapi_add_vm_test(vm_smoke COMMAND vm_smoke SETUP vivid gpio-sim vimc TIMEOUT 240)

# libcamera on vimc, where libcamera is found (Debian's 0.0.3 on the host, the sysroot's for arm64).
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(MOCAPI_VM_LIBCAMERA QUIET IMPORTED_TARGET libcamera)
endif()
if(MOCAPI_VM_LIBCAMERA_FOUND)
  add_executable(vm_libcamera test_vm_libcamera.cpp)
  target_link_libraries(vm_libcamera PRIVATE PkgConfig::MOCAPI_VM_LIBCAMERA GTest::gtest GTest::gtest_main mocapi_warnings)
  mocapi_add_vm_test(vm_libcamera COMMAND vm_libcamera SETUP vimc TIMEOUT 240)
endif()
