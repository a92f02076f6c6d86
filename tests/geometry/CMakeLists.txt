# One test executable per tests/geometry/test_*.cpp, each linking mocapi_fw (which brings dsp).
file(GLOB MOCAPI_DSP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS MOCAPI_DSP_TESTS)
  get_filename_component(name ${src} NAME_WE)
  mocapi_add_test(geometry_${name} SOURCES ${src} LIBS mocapi_fw LABELS geometry)
endforeach()
