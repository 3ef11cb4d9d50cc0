# tangible_warnings: the warning set every target of ours uses; -Werror behind TANGIBLE_WERROR.
add_library(tangible_warnings INTERFACE)
target_compile_options(tangible_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(TANGIBLE_WERROR)
  target_compile_options(tangible_warnings INTERFACE -Werror)
endif()

# tangible_options: sanitizers and -march=native, applied to everything we build.
add_library(tangible_options INTERFACE)
if(TANGIBLE_NATIVE)
  target_compile_options(tangible_options INTERFACE -march=native)
endif()
if(TANGIBLE_SANITIZE)
  target_compile_options(tangible_options INTERFACE -fsanitize=${TANGIBLE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(tangible_options INTERFACE -fsanitize=${TANGIBLE_SANITIZE})
endif()
