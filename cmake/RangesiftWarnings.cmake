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
endif()
target_compile_features(rangesift_flags INTERFACE cxx_std_23)
