# orate_library(NAME SOURCES ... DEPS ...): one module = one library `orate_NAME`, alias
# `orate::NAME`, public headers in src/NAME/include. Dependencies only point down the module list of
# DESIGN.md; CMake enforces that because a module can only link targets defined before it.
function(orate_apply_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion)
endfunction()

function(orate_apply_sanitizers target)
  if(ORATE_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

function(orate_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(orate_${name} STATIC ${ARG_SOURCES})
  add_library(orate::${name} ALIAS orate_${name})
  target_include_directories(orate_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_features(orate_${name} PUBLIC cxx_std_20)
  target_link_libraries(orate_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  orate_apply_warnings(orate_${name})
  orate_apply_sanitizers(orate_${name})
endfunction()
