# The browser viewer's end-to-end test (docs/web.md): `orate serve` and the viewer it serves, in
# headless Chromium driven by playwright-core (web/node_modules). Registered when node, the viewer
# (cmake/OrateWeb.cmake), playwright-core and Chromium are all there; skipped otherwise.
if(DEFINED ENV{ORATE_CHROMIUM})
  set(_orate_chromium "$ENV{ORATE_CHROMIUM}")
else()
  set(_orate_chromium "/usr/bin/chromium")
endif()
set(_orate_web_missing "")
if(NOT ORATE_NODE)
  list(APPEND _orate_web_missing "node")
else()
  execute_process(COMMAND "${ORATE_NODE}" --version OUTPUT_VARIABLE _orate_node_version
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  string(REGEX REPLACE "^v" "" _orate_node_version "${_orate_node_version}")
  if(_orate_node_version VERSION_LESS 20)
    list(APPEND _orate_web_missing "Node.js 20 or later (playwright-core; this is ${_orate_node_version})")
  endif()
endif()
if(NOT TARGET orate_web)
  list(APPEND _orate_web_missing "the bundled viewer (npm ci in web/)")
endif()
if(NOT EXISTS "${PROJECT_SOURCE_DIR}/web/node_modules/playwright-core/package.json")
  list(APPEND _orate_web_missing "web/node_modules/playwright-core (npm ci in web/)")
endif()
if(NOT EXISTS "${_orate_chromium}")
  list(APPEND _orate_web_missing "Chromium at ${_orate_chromium} (apt-get install chromium, or set ORATE_CHROMIUM)")
endif()
if(_orate_web_missing)
  list(JOIN _orate_web_missing ", " _orate_web_missing)
  message(STATUS "web viewer test: skipped (missing ${_orate_web_missing})")
  return()
endif()

add_test(NAME web_viewer
  COMMAND "${ORATE_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.mjs" $<TARGET_FILE:orate>
          "${CMAKE_CURRENT_BINARY_DIR}/viewer.png")
set_tests_properties(web_viewer PROPERTIES LABELS "web" TIMEOUT 300 RUN_SERIAL TRUE
  ENVIRONMENT "ORATE_CHROMIUM=${_orate_chromium}")
