# One test executable per tests/geometry/test_*.cpp, each linking the tracking library and the
# real-number camera model (mocapi_model), not the firmware; test_tracker_partial runs the
# product's configuration path (take/config, app/dsp_config) and links mocapi_fw.
file(GLOB MOCAPI_DSP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS MOCAPI_DSP_TESTS)
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "test_tracker_partial")
    mocapi_add_test(geometry_${name} SOURCES ${src} LIBS mocapi_fw LABELS geometry)
  else()
    mocapi_add_test(geometry_${name} SOURCES ${src} LIBS mocapi_model mocapi_track LABELS geometry)
  endif()
endforeach()
