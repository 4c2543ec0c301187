// Contact sheets: frames tiled in rows, each labelled underneath. blendshape_sheet is an avatar's
// ARKit-52 blendshapes: the face at rest, then each of the 52 at weight 1, in ARKit's order (a
// target the avatar lacks is labelled "missing" and shows the rest face); `orate avatar sheet`
// writes it, and docs/avatar.md shows the built-in avatar's.
//
//   auto context = orate::render::GlContext::create();
//   orate::render::Image sheet = orate::render::blendshape_sheet(avatar, {});
//   orate::render::write_png("sheet.png", sheet.width, sheet.height, sheet.rgba, false);
//
//   orate::render::ContactSheet words(480, 270, 4, {"three (three)", "you (you)"});
//   words.place(0, rgba, 1280, 720, 400, 225);    // a 480x270 region of a rendered frame
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "orate/avatar/avatar.hpp"
#include "orate/render/camera.hpp"
#include "orate/render/image.hpp"

namespace orate::render {

class ContactSheet {
 public:
  // One tile a label, `columns` a row. Labels are drawn at twice the font's size when the longest
  // fits a tile so. Throws orate::Error for a tile outside [16, 4096] pixels a side, columns
  // outside [1, tiles] or no labels.
  ContactSheet(int tile_width, int tile_height, int columns, std::vector<std::string> labels);
  // Copies the tile-sized region at (left, top) of a frame (RGBA8, rows bottom first as the
  // renderer reads them back) into tile `index` (the region is clamped into the frame).
  void place(int index, std::span<const std::uint8_t> frame, int frame_width, int frame_height,
             int left, int top);
  const Image& image() const { return image_; }

 private:
  int tile_width_, tile_height_, columns_, scale_;
  std::vector<std::string> labels_;
  Image image_;
};

struct SheetOptions {
  int tile = 240;     // pixels a side, [64, 1024]
  int columns = 8;    // [1, 53]
  Shot shot = Shot::face;
};

// Needs a current GlContext. Throws orate::Error for options out of range or an avatar the
// renderer cannot frame (no head or hips bone).
Image blendshape_sheet(const avatar::Avatar& avatar, const SheetOptions& options);

}  // namespace orate::render
