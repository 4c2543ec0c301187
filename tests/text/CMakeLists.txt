orate_test(test_text SOURCES test_tokenize.cpp DEPS orate::text LABELS unit)
