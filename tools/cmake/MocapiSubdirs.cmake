# mocapi_add_each_subdirectory(): add_subdirectory() for every folder beside the calling
# CMakeLists.txt that has a CMakeLists.txt of its own (tests/ and tools/: one subject or one
# tool a folder; a new folder is picked up on the next configure).
function(mocapi_add_each_subdirectory)
  file(GLOB _dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
  foreach(dir IN LISTS _dirs)
    if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endfunction()
