# tangible_warnings: the warning set every target of ours uses; -Werror behind TANGIBLE_WERROR.
add_library(tangible_warnings INTERFACE)
target_compile_options(tangible_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # GCC 12 reports std::string concatenation at -O3 as overlapping memcpy (GCC bug 105329,
  # a false positive in libstdc++'s inlined code), so -Wrestrict cannot be an error here.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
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
