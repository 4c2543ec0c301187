#include "orate/render/gl_context.hpp"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <algorithm>
#include <cstdlib>
#include <string_view>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"

namespace orate::render {

struct GlContext::Egl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  ~Egl() {
    if (display == EGL_NO_DISPLAY) return;
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
    eglTerminate(display);
  }
};

std::unique_ptr<GlContext> GlContext::create() {
  std::unique_ptr<GlContext> made(new GlContext());
  made->egl_ = std::make_unique<Egl>();
  auto& egl = *made->egl_;
  // Mesa's surfaceless platform first; where a build lacks it, the EGL device platform (a GPU,
  // or Mesa's software device), which is headless too. ORATE_EGL_PLATFORM=device forces the
  // second (to test it).
  const char* forced = std::getenv("ORATE_EGL_PLATFORM");
  const bool device_only = forced && std::string_view(forced) == "device";
  EGLint major = 0, minor = 0;
  made->info_.platform = "surfaceless";
  if (!device_only) {
    egl.display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (egl.display != EGL_NO_DISPLAY && !eglInitialize(egl.display, &major, &minor))
      egl.display = EGL_NO_DISPLAY;
  }
  if (egl.display == EGL_NO_DISPLAY) made->info_.platform = "device";
  if (egl.display == EGL_NO_DISPLAY && epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration")) {
    EGLDeviceEXT devices[8];
    EGLint count = 0;
    if (eglQueryDevicesEXT(8, devices, &count))
      for (EGLint d = 0; d < count && egl.display == EGL_NO_DISPLAY; ++d) {
        egl.display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[d], nullptr);
        if (egl.display != EGL_NO_DISPLAY && !eglInitialize(egl.display, &major, &minor))
          egl.display = EGL_NO_DISPLAY;
      }
  }
  if (egl.display == EGL_NO_DISPLAY)
    fail("OpenGL: no headless EGL display, surfaceless or device (install Mesa's libegl-mesa0 "
         "and libgl1-mesa-dri)");

  if (!eglBindAPI(EGL_OPENGL_API)) fail("OpenGL: EGL cannot bind the desktop OpenGL API");
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  // Surfaceless rendering needs no config (EGL_KHR_no_config_context).
  egl.context = eglCreateContext(egl.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (egl.context == EGL_NO_CONTEXT)
    fail("OpenGL: cannot create a 4.5 core context (EGL error 0x{:x})", eglGetError());
  if (!eglMakeCurrent(egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl.context))
    fail("OpenGL: cannot make the context current (EGL error 0x{:x})", eglGetError());
  auto text = [](GLenum name) {
    const auto* value = reinterpret_cast<const char*>(glGetString(name));
    return std::string(value ? value : "");
  };
  made->info_.renderer = text(GL_RENDERER);
  made->info_.version = text(GL_VERSION);
  made->info_.slow_software = made->info_.renderer.find("softpipe") != std::string::npos;
  if (made->info_.slow_software)
    log::warn("OpenGL renders with softpipe ({}), about 15x slower than llvmpipe",
              made->info_.renderer);
  return made;
}

GlContext::~GlContext() = default;

Framebuffer::Framebuffer(int width, int height, int samples)
    : width_(width), height_(height), samples_(1) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    fail("framebuffer size {}x{} is out of range", width, height);
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = std::clamp(samples, 1, std::max(1, static_cast<int>(max_samples)));
  const bool multisampled = samples_ > 1;

  glCreateFramebuffers(1, &draw_fbo_);
  glCreateRenderbuffers(1, &depth_);
  glNamedRenderbufferStorageMultisample(depth_, multisampled ? samples_ : 0, GL_DEPTH_COMPONENT24,
                                        width, height);
  if (multisampled) {
    glCreateRenderbuffers(1, &color_);
    glNamedRenderbufferStorageMultisample(color_, samples_, GL_RGBA8, width, height);
    glNamedFramebufferRenderbuffer(draw_fbo_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  } else {
    glCreateTextures(GL_TEXTURE_2D, 1, &color_);
    glTextureStorage2D(color_, 1, GL_RGBA8, width, height);
    glTextureParameteri(color_, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(color_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(color_, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(color_, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glNamedFramebufferTexture(draw_fbo_, GL_COLOR_ATTACHMENT0, color_, 0);
  }
  glNamedFramebufferRenderbuffer(draw_fbo_, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (glCheckNamedFramebufferStatus(draw_fbo_, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    fail("OpenGL: the {}x{} framebuffer ({} samples) is incomplete", width, height, samples_);
  if (multisampled) {
    glCreateFramebuffers(1, &resolve_fbo_);
    glCreateRenderbuffers(1, &resolve_color_);
    glNamedRenderbufferStorage(resolve_color_, GL_RGBA8, width, height);
    glNamedFramebufferRenderbuffer(resolve_fbo_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                   resolve_color_);
  }
}

Framebuffer::~Framebuffer() {
  const GLuint framebuffers[] = {draw_fbo_, resolve_fbo_};
  const GLuint renderbuffers[] = {depth_, resolve_color_};
  glDeleteFramebuffers(2, framebuffers);
  glDeleteRenderbuffers(2, renderbuffers);
  if (samples_ > 1) glDeleteRenderbuffers(1, &color_);
  else glDeleteTextures(1, &color_);
}

void Framebuffer::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, draw_fbo_);
  glViewport(0, 0, width_, height_);
}

void Framebuffer::read_rgba(std::span<std::uint8_t> rgba) const {
  read_rgba_region(0, 0, width_, height_, rgba);
}

void Framebuffer::read_rgba_region(int x, int y, int w, int h, std::span<std::uint8_t> rgba) const {
  if (rgba.size() != static_cast<std::size_t>(width_) * height_ * 4)
    fail("framebuffer read-back needs {} bytes, got {}", static_cast<std::size_t>(width_) * height_ * 4, rgba.size());
  if (x < 0 || y < 0 || w <= 0 || h <= 0 || x + w > width_ || y + h > height_)
    fail("framebuffer region {}x{} at ({}, {}) is outside the {}x{} target", w, h, x, y, width_, height_);
  if (resolve_fbo_)
    glBlitNamedFramebuffer(draw_fbo_, resolve_fbo_, x, y, x + w, y + h, x, y, x + w, y + h,
                           GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_ ? resolve_fbo_ : draw_fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_PACK_ROW_LENGTH, width_);
  glReadPixels(x, y, w, h, GL_RGBA, GL_UNSIGNED_BYTE,
               rgba.data() + (static_cast<std::size_t>(y) * width_ + x) * 4);
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
}

}  // namespace orate::render
