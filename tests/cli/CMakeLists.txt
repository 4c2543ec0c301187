# End-to-end tests of the orate executable: a script runs each command and checks exit status,
# stderr and outputs.
add_test(NAME cli_end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:orate> ${ORATE_DATA_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/work ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_end_to_end PROPERTIES LABELS "integration" TIMEOUT 600)
# The face commands: animate --lip-model, eval face, train face (when orate-train is built).
add_test(NAME cli_face
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_face_cli.sh $<TARGET_FILE:orate> ${ORATE_DATA_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/work-face ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_face PROPERTIES LABELS "integration" TIMEOUT 600)
# orate render / say: MP4, frames and stills, and the errors of bad avatars, options and outputs.
add_test(NAME cli_render
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_render_cli.sh $<TARGET_FILE:orate> ${ORATE_DATA_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/work-render ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_render PROPERTIES LABELS "integration" TIMEOUT 600)
