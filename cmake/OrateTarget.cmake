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

# orate_source_fingerprint(TARGET DEFINE FILE...): compiles TARGET with DEFINE="..." set to the
# first 16 hex digits of the SHA-256 of FILE... (paths relative to the calling folder), and
# re-runs CMake when one of them changes. Cached built-in assets (the default avatar, the default
# motion database) carry it in their names, so a change to the code that makes them makes them
# afresh.
function(orate_source_fingerprint target define)
  set(content "")
  foreach(file IN LISTS ARGN)
    get_filename_component(path "${file}" ABSOLUTE)
    file(READ "${path}" text)
    string(APPEND content "${file}\n${text}\n")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${path}")
  endforeach()
  string(SHA256 hash "${content}")
  string(SUBSTRING "${hash}" 0 16 hash)
  target_compile_definitions(${target} PRIVATE ${define}="${hash}")
endfunction()
