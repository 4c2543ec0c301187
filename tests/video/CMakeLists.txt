orate_test(test_video SOURCES test_mp4_writer.cpp DEPS orate::video PkgConfig::LIBAV LABELS unit)
