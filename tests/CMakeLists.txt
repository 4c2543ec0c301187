# orate_test(NAME SOURCES ... DEPS ... LABELS ...): one GoogleTest executable, its cases registered
# with CTest. Tests find the shared data through ORATE_DATA_DIR (compile definition), and skip
# themselves when it is absent.
function(orate_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE ORATE_DATA_DIR="${ORATE_DATA_DIR}"
    ORATE_BINARY_DIR="${PROJECT_BINARY_DIR}" ORATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  orate_apply_warnings(${name})
  orate_apply_sanitizers(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(audio)
add_subdirectory(text)
add_subdirectory(speech)
add_subdirectory(face)
add_subdirectory(motion)
add_subdirectory(body)
add_subdirectory(avatar)
add_subdirectory(render)
add_subdirectory(video)
add_subdirectory(pipeline)
add_subdirectory(cli)
