// A contact sheet of an avatar's ARKit-52 blendshapes: the face at rest, then each of the 52 at
// weight 1, in ARKit's order, one labelled tile each (a target the avatar lacks is labelled
// "missing" and shows the rest face). `orate avatar sheet` writes it; docs/avatar.md shows the
// built-in avatar's.
//
//   auto context = orate::render::GlContext::create();
//   orate::render::Image sheet = orate::render::blendshape_sheet(avatar, {});
//   orate::render::write_png("sheet.png", sheet.width, sheet.height, sheet.rgba, false);
#pragma once

#include "orate/avatar/avatar.hpp"
#include "orate/render/camera.hpp"
#include "orate/render/image.hpp"

namespace orate::render {

struct SheetOptions {
  int tile = 240;     // pixels a side, [64, 1024]
  int columns = 8;    // [1, 53]
  Shot shot = Shot::face;
};

// Needs a current GlContext. Throws orate::Error for options out of range or an avatar the
// renderer cannot frame (no head or hips bone).
Image blendshape_sheet(const avatar::Avatar& avatar, const SheetOptions& options);

}  // namespace orate::render
