// PNG/JPEG decoding and PNG writing with Debian's stb (libstb); see image.hpp.
#include "orate/render/image.hpp"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cstdio>
#include <memory>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"

namespace orate::render {

Image load_image(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    fail("{}: no such image file", path.string());
  int width = 0, height = 0, channels = 0;
  // The size from the header first: a huge image is refused before it is decoded.
  if (stbi_info(path.c_str(), &width, &height, &channels) &&
      (width > kMaxImageSide || height > kMaxImageSide))
    fail("{}: the image is {}x{}, larger than {} pixels a side; scale it down", path.string(),
         width, height, kMaxImageSide);
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load(path.c_str(), &width, &height, &channels, 4), stbi_image_free);
  if (!pixels)
    fail("{}: not a PNG or JPEG image that decodes ({})", path.string(), stbi_failure_reason());
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.assign(pixels.get(), pixels.get() + static_cast<std::size_t>(width) * height * 4);
  return image;
}

void write_png(const std::filesystem::path& path, int width, int height,
               std::span<const std::uint8_t> rgba, bool bottom_up) {
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  if (width <= 0 || height <= 0 || rgba.size() != row * static_cast<std::size_t>(height))
    fail("{}: {} bytes are not a {}x{} RGBA image", path.string(), rgba.size(), width, height);
  // Opaque RGB, top row first: PNG's order.
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    const std::size_t source = static_cast<std::size_t>(bottom_up ? height - 1 - y : y) * row;
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(static_cast<std::size_t>(y) * width + x) * 3 + c] = rgba[source + static_cast<std::size_t>(x) * 4 + c];
  }
  AtomicOutput out(path);
  if (!stbi_write_png(out.temp_path().c_str(), width, height, 3, rgb.data(), width * 3))
    fail("{}: cannot write the PNG (disk full or not writable?)", path.string());
  out.commit();
}

}  // namespace orate::render
