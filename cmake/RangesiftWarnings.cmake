# One interface target that every rangesift target links: warnings, sanitizers, standard.
add_library(rangesift_flags INTERFACE)
target_compile_options(rangesift_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                 -Wold-style-cast -Wcast-align -Wnull-dereference)
if(RANGESIFT_WERROR)
  target_compile_options(rangesift_flags INTERFACE -Werror)
endif()
if(RANGESIFT_SANITIZE)
  string(REPLACE ";" "," _san "${RANGESIFT_SANITIZE}")
  target_compile_options(rangesift_flags INTERFACE -fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(rangesift_flags INTERFACE -fsanitize=${_san})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 with -fsanitize=address at -O1 reports std::function inside libstdc++'s <regex> as maybe-uninitialized
    # (a known false positive of the sanitizer's instrumentation); the Release build keeps the warning.
    target_compile_options(rangesift_flags INTERFACE -Wno-maybe-uninitialized)
  endif()
endif()
target_compile_features(rangesift_flags INTERFACE cxx_std_23)
