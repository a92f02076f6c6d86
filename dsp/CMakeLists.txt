# Two libraries under one rule set: integer only, no heap, no OS headers, no exceptions or
# RTTI (tools/checks reads both archives and every source here; both headers live in
# include/dsp/):
#   mocapi_dsp    image to blobs: YUV->HSV, background, classification, morphology, labelling,
#                 rims, the Detector (detect.hpp -> blob.hpp's DetectResult). Depends on nothing
#                 in the tree.
#   mocapi_track  blobs to poses: fixed-point geometry, quaternions, One Euro, the Tracker
#                 (tracker.hpp -> pose.hpp's PoseFrame). Links mocapi_dsp (blob.hpp, fixed.hpp).
# Portable sources: src/*.cpp except the instruction-set files (*_sse41, *_avx2, *_neon),
# which get their own flags and are chosen once at start-up.
file(GLOB MOCAPI_DSP_ALL CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(MOCAPI_TRACK_SOURCES ${MOCAPI_DSP_ALL})
list(FILTER MOCAPI_TRACK_SOURCES INCLUDE REGEX "/(geometry|one_euro|quat|tracker|tracker_[a-z]+)\\.cpp$")
set(MOCAPI_DSP_PORTABLE ${MOCAPI_DSP_ALL})
list(FILTER MOCAPI_DSP_PORTABLE EXCLUDE REGEX "_(sse41|avx2|neon)\\.cpp$")
list(REMOVE_ITEM MOCAPI_DSP_PORTABLE ${MOCAPI_TRACK_SOURCES})
set(MOCAPI_DSP_SIMD ${MOCAPI_DSP_ALL})
list(FILTER MOCAPI_DSP_SIMD INCLUDE REGEX "_(sse41|avx2|neon)\\.cpp$")

add_library(mocapi_dsp STATIC ${MOCAPI_DSP_PORTABLE})
target_include_directories(mocapi_dsp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_library(mocapi_track STATIC ${MOCAPI_TRACK_SOURCES})
target_link_libraries(mocapi_track PUBLIC mocapi_dsp)
foreach(lib mocapi_dsp mocapi_track)
  target_link_libraries(${lib} PRIVATE mocapi_warnings)
  target_compile_options(${lib} PRIVATE -fno-exceptions -fno-rtti -Wconversion -Wsign-conversion
    ${MOCAPI_BOARD_CPU_FLAGS})
endforeach()

# Integer-only by construction where the compiler allows it: no FP/SIMD registers at all.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|aarch64|arm64)$")
  set_source_files_properties(${MOCAPI_DSP_PORTABLE} ${MOCAPI_TRACK_SOURCES} PROPERTIES COMPILE_OPTIONS
    "-mgeneral-regs-only")
endif()

# MOCAPI_DSP_X86_SIMD / MOCAPI_DSP_NEON tell the portable dispatch code which kernels
# exist (portable files cannot test __ARM_NEON: -mgeneral-regs-only hides it).
foreach(src IN LISTS MOCAPI_DSP_SIMD)
  if(src MATCHES "_sse41\\.cpp$" AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
    target_sources(mocapi_dsp PRIVATE ${src})
    set_source_files_properties(${src} PROPERTIES COMPILE_OPTIONS "-msse4.1")
    target_compile_definitions(mocapi_dsp PRIVATE MOCAPI_DSP_X86_SIMD=1)
  elseif(src MATCHES "_avx2\\.cpp$" AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
    target_sources(mocapi_dsp PRIVATE ${src})
    set_source_files_properties(${src} PROPERTIES COMPILE_OPTIONS "-mavx2")
    target_compile_definitions(mocapi_dsp PRIVATE MOCAPI_DSP_X86_SIMD=1)
  elseif(src MATCHES "_neon\\.cpp$" AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|arm.*)$")
    target_sources(mocapi_dsp PRIVATE ${src})
    target_compile_definitions(mocapi_dsp PRIVATE MOCAPI_DSP_NEON=1)
  endif()
endforeach()
