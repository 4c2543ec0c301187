# The browser viewer (web/, docs/web.md): bundled by esbuild from web/node_modules into
# ${CMAKE_BINARY_DIR}/web (index.html, viewer.js, viewer.css), the folder `orate serve` serves by
# default. Defines the target orate_web (built with ALL) and sets ORATE_WEB_DIR to that folder.
# Without node or web/node_modules (`npm ci` in web/, which tools/setup.sh runs) it says so and
# defines neither, so the C++ build goes on without a viewer.
#
#   include(OrateWeb)          # from the top-level CMakeLists.txt (cmake/ is on CMAKE_MODULE_PATH)
unset(ORATE_WEB_DIR)
set(_orate_web_source "${PROJECT_SOURCE_DIR}/web")
find_program(ORATE_NODE NAMES node nodejs DOC "Node.js, to bundle the web viewer and run its test")
if(NOT ORATE_NODE)
  message(STATUS "web viewer: not built (no node on the PATH; tools/setup.sh installs it)")
  return()
endif()
if(NOT EXISTS "${_orate_web_source}/node_modules/three/package.json" OR
   NOT EXISTS "${_orate_web_source}/node_modules/esbuild/package.json")
  message(STATUS "web viewer: not built (no web/node_modules: run `npm ci` in web/, or tools/setup.sh)")
  return()
endif()

set(ORATE_WEB_DIR "${CMAKE_BINARY_DIR}/web")
file(GLOB _orate_web_inputs CONFIGURE_DEPENDS "${_orate_web_source}/src/*")
set(_orate_web_outputs "${ORATE_WEB_DIR}/index.html" "${ORATE_WEB_DIR}/viewer.js" "${ORATE_WEB_DIR}/viewer.css")
add_custom_command(
  OUTPUT ${_orate_web_outputs}
  COMMAND "${ORATE_NODE}" "${_orate_web_source}/build.mjs" --outdir "${ORATE_WEB_DIR}"
  DEPENDS ${_orate_web_inputs} "${_orate_web_source}/build.mjs" "${_orate_web_source}/package-lock.json"
  WORKING_DIRECTORY "${_orate_web_source}"
  COMMENT "Bundling the web viewer into ${ORATE_WEB_DIR}"
  VERBATIM)
add_custom_target(orate_web ALL DEPENDS ${_orate_web_outputs})
message(STATUS "web viewer: bundled into ${ORATE_WEB_DIR}")
