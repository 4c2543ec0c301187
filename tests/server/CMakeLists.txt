# The live server: its pieces in C++ (GoogleTest), the running server over WebSockets (Node's
# WebSocket client: robustness_test.mjs).
orate_test(test_server SOURCES test_phrases.cpp test_protocol.cpp test_live_session.cpp
  DEPS orate::server LABELS integration)

# The running `orate serve` under hostile and careless clients: malformed and oversized
# messages, garbage TCP, a client that never reads, abrupt disconnects, a connection storm.
# Node 20's WebSocket client is behind --experimental-websocket (built in from Node 22).
find_program(ORATE_NODE node)
set(_orate_node_version "")
if(ORATE_NODE)
  execute_process(COMMAND ${ORATE_NODE} --version OUTPUT_VARIABLE _orate_node_version
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  string(REGEX REPLACE "^v" "" _orate_node_version "${_orate_node_version}")
endif()
if(ORATE_NODE AND _orate_node_version VERSION_GREATER_EQUAL 20.10)
  add_test(NAME server_robustness
    COMMAND ${ORATE_NODE} --experimental-websocket ${CMAKE_CURRENT_SOURCE_DIR}/robustness_test.mjs
            $<TARGET_FILE:orate>)
  set_tests_properties(server_robustness PROPERTIES LABELS integration TIMEOUT 300
    ENVIRONMENT "OPENBLAS_NUM_THREADS=1" RUN_SERIAL TRUE)
else()
  message(STATUS "no Node.js 20.10 or later (its WebSocket client): the server robustness test "
                 "(tests/server/robustness_test.mjs) is skipped")
endif()
