orate_test(test_text SOURCES test_tokenize.cpp test_normalize.cpp test_markup.cpp test_analysis.cpp
           DEPS orate::text LABELS unit)
# The acceptance set (data/labelled_*.tsv): precision, recall, intention accuracy, speed.
orate_test(test_text_acceptance SOURCES test_acceptance.cpp DEPS orate::text LABELS unit)
