# libFuzzer targets for every parser of untrusted bytes (build with the `fuzz` preset:
# clang-14, -fsanitize=fuzzer-no-link,address,undefined on the whole tree). Run them with
# tools/fuzz/run.sh, which seeds each from files in the tree and bounds the time.
option(MOCAPI_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(NOT MOCAPI_FUZZ)
  return()
endif()
foreach(t y4m raw_yuyv timestamps config calib_file calib_points detect)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE mocapi_fw)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
