orate_test(test_core SOURCES test_utf8.cpp test_file.cpp test_timeline.cpp test_progress.cpp
  DEPS orate::core LABELS unit)
