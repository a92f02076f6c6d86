# The libcamera frame source (hal/libcamera_source.hpp): the error without a camera here, and
# capture from the kernel's vimc driver in the test VM.
mocapi_add_test(libcamera_host SOURCES test_libcamera_host.cpp LIBS mocapi_hal LABELS hal)
target_compile_definitions(libcamera_host PRIVATE MOCAPI_HAVE_LIBCAMERA=${MOCAPI_HAVE_LIBCAMERA})
if(MOCAPI_HAVE_LIBCAMERA)
  add_executable(libcamera_vm test_libcamera_vm.cpp)
  target_link_libraries(libcamera_vm PRIVATE mocapi_hal GTest::gtest GTest::gtest_main mocapi_warnings)
  if(COMMAND mocapi_add_vm_test)
    mocapi_add_vm_test(libcamera_vm COMMAND libcamera_vm SETUP vimc LABELS hal TIMEOUT 240)
  endif()
endif()
