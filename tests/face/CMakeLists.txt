orate_test(test_face
  SOURCES test_arkit.cpp test_livelink_csv.cpp test_coarticulation.cpp test_articulation.cpp
  DEPS orate::face LABELS unit)
