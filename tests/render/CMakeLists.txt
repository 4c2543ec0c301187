orate_test(test_render SOURCES test_gl_context.cpp DEPS orate::render PkgConfig::EPOXY LABELS unit)
