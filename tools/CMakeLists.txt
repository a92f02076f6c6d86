# Host-side tools. Each subfolder with a CMakeLists.txt is one tool (tools/cmake/MocapiSubdirs.cmake).
mocapi_add_each_subdirectory()
