# Unit tests: synthetic skeletons and files only.
orate_test(test_motion
  SOURCES test_quaternion.cpp test_skeleton.cpp test_bvh.cpp test_clip.cpp test_bone_map.cpp
          test_analysis.cpp test_retarget.cpp
          test_ik.cpp test_default_skeleton.cpp
  DEPS orate::motion
  LABELS unit)

# Integration tests on the shared mocap (ZEGGS, Bandai Namco); they skip without the data.
orate_test(test_motion_data
  SOURCES test_motion_data.cpp test_retarget_data.cpp
  DEPS orate::motion
  LABELS integration)
