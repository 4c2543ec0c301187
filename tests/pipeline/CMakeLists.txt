orate_test(test_pipeline SOURCES test_analyze.cpp DEPS orate::pipeline LABELS integration)
