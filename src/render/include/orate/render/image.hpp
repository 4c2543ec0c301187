// RGBA8 images in and out: a background image (PNG or JPEG) and PNG frame dumps.
//
//   orate::render::Image background = orate::render::load_image("studio.jpg");
//   orate::render::write_png("frame_0001.png", 1280, 720, rgba, /*bottom_up=*/true);
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace orate::render {

// An RGBA8 image, rows top to bottom.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;
};

// The largest image side the renderer takes as a texture (every Mesa driver does; llvmpipe's
// limit is twice this).
constexpr int kMaxImageSide = 8192;

// Decodes a PNG or JPEG file. Throws orate::Error naming the file when it is missing, does not
// decode, or is larger than kMaxImageSide pixels a side.
Image load_image(const std::filesystem::path& path);

// Writes width x height RGBA8 pixels (rows bottom first when bottom_up, as OpenGL reads them) as
// an opaque PNG, atomically. Throws orate::Error naming the file on failure.
void write_png(const std::filesystem::path& path, int width, int height,
               std::span<const std::uint8_t> rgba, bool bottom_up);

}  // namespace orate::render
