orate_test(test_face
  SOURCES test_arkit.cpp test_livelink_csv.cpp test_coarticulation.cpp test_articulation.cpp
  DEPS orate::face LABELS unit)
orate_test(test_face_expressions SOURCES test_expression.cpp DEPS orate::face LABELS unit)
# Upper face, eyes, expressions and fusion through pipeline::animate (synthesised speech).
orate_test(test_face_layers SOURCES test_face_layers.cpp DEPS orate::pipeline LABELS integration)
# The learned lip model's runtime and the committed weights (assets/models/lips.olip).
orate_test(test_lip_model SOURCES test_lip_model.cpp DEPS orate::face LABELS unit)
# The learned upper face's runtime and the committed weights (assets/models/upper_face.oupf).
orate_test(test_upper_face_model SOURCES test_upper_face_model.cpp DEPS orate::face LABELS unit)
