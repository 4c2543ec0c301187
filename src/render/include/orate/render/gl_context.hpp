// A headless OpenGL 4.5 core context and an offscreen framebuffer to draw into.
//
//   auto context = orate::render::GlContext::create();   // EGL surfaceless (Mesa llvmpipe)
//   orate::render::Framebuffer target(1280, 720, 4);      // 4x MSAA
//   target.bind();
//   ... draw ...
//   std::vector<std::uint8_t> rgba(1280 * 720 * 4);
//   target.read_rgba(rgba);                               // resolves MSAA; bottom row first
//
// No window system is needed: the context runs on Mesa's EGL surfaceless platform, or where that
// is missing on the EGL device platform (EGL_EXT_device_enumeration: a GPU or Mesa's software
// device). A context is
// current on the thread that created it; use it from that thread only.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace orate::render {

struct ContextInfo {
  std::string renderer;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string version;   // GL_VERSION
  std::string platform;  // the EGL platform: "surfaceless" (Mesa's) or "device" (the fallback)
  bool slow_software = false;  // softpipe: about 15x slower than llvmpipe
};

class GlContext {
 public:
  // Throws orate::Error when no OpenGL 4.5 core context can be made (no Mesa EGL driver), naming
  // what failed and the package that provides it. Warns on softpipe.
  static std::unique_ptr<GlContext> create();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  const ContextInfo& info() const { return info_; }

 private:
  GlContext() = default;
  struct Egl;
  std::unique_ptr<Egl> egl_;
  ContextInfo info_;
};

// A colour + depth render target of its own size, optionally multisampled.
class Framebuffer {
 public:
  // samples: 1 (no MSAA) or 2, 4, 8; clamped to what the driver supports.
  Framebuffer(int width, int height, int samples);
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  void bind() const;  // also sets the viewport
  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return samples_; }

  // RGBA8, width * height * 4 bytes, bottom row first (OpenGL's order).
  void read_rgba(std::span<std::uint8_t> rgba) const;
  // The pixels of the rectangle (x, y, w, h; y from the bottom) into their place in `rgba`, a
  // whole frame as read_rgba gives it.
  void read_rgba_region(int x, int y, int w, int h, std::span<std::uint8_t> rgba) const;
  // A single-sampled target's colour as a texture (for a post pass); 0 when multisampled.
  unsigned color_texture() const { return samples_ > 1 ? 0 : color_; }

 private:
  int width_, height_, samples_;
  // The multisampled (or the only) target: colour is a renderbuffer when multisampled, else a
  // texture.
  unsigned draw_fbo_ = 0, color_ = 0, depth_ = 0;
  unsigned resolve_fbo_ = 0, resolve_color_ = 0;       // single-sampled copy for read-back
};

}  // namespace orate::render
