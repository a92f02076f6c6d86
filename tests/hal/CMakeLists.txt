# hal against a fake kernel (label hal): what no real driver does on demand.
mocapi_add_test(hal_v4l2 SOURCES test_v4l2_source.cpp test_v4l2_list.cpp fake_v4l2.cpp
  LIBS mocapi_hal mocapi_fw LABELS hal)
if(MOCAPI_HAVE_TURBOJPEG)
  target_link_libraries(hal_v4l2 PRIVATE PkgConfig::MOCAPI_TURBOJPEG)
  target_compile_definitions(hal_v4l2 PRIVATE MOCAPI_HAVE_TURBOJPEG=1)
endif()
