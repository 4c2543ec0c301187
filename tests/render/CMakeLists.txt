orate_test(test_render
  SOURCES test_gl_context.cpp test_camera.cpp test_avatar_renderer.cpp test_image.cpp
  DEPS orate::render orate::avatar PkgConfig::EPOXY LABELS unit)
