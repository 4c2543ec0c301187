orate_test(test_pipeline SOURCES test_analyze.cpp test_body.cpp test_avatar_animation.cpp test_cache.cpp
    test_gesture_sheet.cpp
  DEPS orate::pipeline LABELS integration)
