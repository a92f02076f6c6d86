# Warnings shared by every target in the tree. dsp adds its own stricter set.
add_library(mocapi_warnings INTERFACE)
target_compile_options(mocapi_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wcast-align -Wunused
  -Werror=return-type -Werror=uninitialized -Werror=format)
