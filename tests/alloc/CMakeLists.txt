# Allocation guard: replaces every allocation entry point in this one test binary
# and asserts that Detector::detect and the wire outputs make none on the processing thread.
# Not under the sanitizers (presets asan, fuzz): ASan owns the allocator.
if(MOCAPI_SANITIZE)
  return()
endif()
mocapi_add_test(alloc_guard SOURCES test_alloc_guard.cpp LIBS mocapi_dsp mocapi_fw util LABELS dsp)
