#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/render/gl_context.hpp"

namespace orate::render {
namespace {

TEST(GlContext, HeadlessCoreContextOnMesa) {
  auto context = GlContext::create();
  EXPECT_FALSE(context->info().renderer.empty());
  EXPECT_NE(context->info().version.find("4.5"), std::string::npos) << context->info().version;
  EXPECT_FALSE(context->info().slow_software) << context->info().renderer;
  EXPECT_EQ(context->info().platform, "surfaceless");
}

TEST(GlContext, DevicePlatformFallbackRenders) {
  // The fallback for an EGL without Mesa's surfaceless platform, forced.
  setenv("ORATE_EGL_PLATFORM", "device", 1);
  std::unique_ptr<GlContext> context;
  try {
    context = GlContext::create();
  } catch (const Error&) {
    unsetenv("ORATE_EGL_PLATFORM");
    throw;
  }
  unsetenv("ORATE_EGL_PLATFORM");
  EXPECT_EQ(context->info().platform, "device");
  EXPECT_NE(context->info().version.find("4.5"), std::string::npos) << context->info().version;
  Framebuffer target(16, 16, 1);
  target.bind();
  glClearColor(0.0f, 1.0f, 0.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  std::vector<std::uint8_t> rgba(16 * 16 * 4);
  target.read_rgba(rgba);
  EXPECT_EQ(rgba[1], 255);
  EXPECT_EQ(rgba[0], 0);
}

TEST(Framebuffer, ClearAndReadBackWithAndWithoutMsaa) {
  auto context = GlContext::create();
  for (int samples : {1, 4}) {
    Framebuffer target(64, 32, samples);
    target.bind();
    glClearColor(1.0f, 0.5f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    std::vector<std::uint8_t> rgba(64 * 32 * 4);
    target.read_rgba(rgba);
    EXPECT_EQ(rgba[0], 255);
    EXPECT_NEAR(rgba[1], 128, 1);
    EXPECT_EQ(rgba[2], 0);
    EXPECT_EQ(rgba[3], 255);
    EXPECT_EQ(rgba[rgba.size() - 4], 255);
  }
}

TEST(Framebuffer, BadSizesAndBuffersAreRefused) {
  auto context = GlContext::create();
  EXPECT_THROW(Framebuffer(0, 10, 1), Error);
  Framebuffer target(8, 8, 1);
  std::vector<std::uint8_t> too_small(10);
  EXPECT_THROW(target.read_rgba(too_small), Error);
}

}  // namespace
}  // namespace orate::render
