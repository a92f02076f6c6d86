# Allocation guard: replaces every allocation entry point in this one test binary
# and asserts that Detector::detect, the whole per-frame Pipeline::process (both
# detections and the tracker), the wire outputs and the live path (hand-off, pairing,
# pipeline, packets) make none on the processing thread.
# Not under the sanitizers (presets asan, fuzz): ASan owns the allocator.
if(MOCAPI_SANITIZE)
  return()
endif()
mocapi_add_test(alloc_guard SOURCES test_alloc_guard.cpp ${PROJECT_SOURCE_DIR}/tests/firmware/tiny_take.cpp
  LIBS mocapi_dsp mocapi_fw util LABELS dsp firmware)
target_include_directories(alloc_guard PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
