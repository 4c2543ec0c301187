# Unit tests: synthetic BVH files written into the test's temp folder.
orate_test(test_body
  SOURCES test_annotation.cpp test_segmentation.cpp test_motion_db.cpp test_retrieval.cpp test_synthesis.cpp
          test_continuation.cpp
          test_gesture_pose.cpp test_gesture_library.cpp
  DEPS orate::body
  LABELS unit)

# Integration tests on the shared mocap (ZEGGS, Bandai Namco); they skip without the data.
orate_test(test_body_data
  SOURCES test_motion_db_data.cpp
  DEPS orate::body
  LABELS integration)
target_compile_definitions(test_body_data PRIVATE
  ORATE_BANDAI_ANNOTATIONS="${PROJECT_SOURCE_DIR}/tests/data/motion-db/bandai.annotations.json")

# Body evaluation metrics: synthetic cases, and the ZEGGS take against its own speech (skips
# without the data; the audio module computes the speech onsets in the test only).
orate_test(test_body_evaluate
  SOURCES test_evaluate.cpp
  DEPS orate::body orate::audio
  LABELS unit integration)
# The committed gesture library (assets/gestures/library.json).
target_compile_definitions(test_body PRIVATE
  ORATE_GESTURE_LIBRARY="${PROJECT_SOURCE_DIR}/assets/gestures/library.json")
