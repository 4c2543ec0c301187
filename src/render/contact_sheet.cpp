// The blendshape contact sheet; see contact_sheet.hpp.
#include "orate/render/contact_sheet.hpp"

#include <stb/stb_easy_font.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "orate/avatar/posing.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/face/arkit.hpp"
#include "orate/render/avatar_renderer.hpp"

namespace orate::render {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

constexpr int kLabelHeight = 22;  // the strip under each tile

// Draws `text` in dark grey into the RGBA image at (x, y), stb_easy_font's quads scaled up
// `scale` times.
void draw_text(Image& image, int x, int y, const std::string& text, int scale) {
  std::vector<char> buffer(text.size() * 300 + 64);
  const int quads = stb_easy_font_print(0.0f, 0.0f, const_cast<char*>(text.c_str()), nullptr,
                                        buffer.data(), static_cast<int>(buffer.size()));
  const auto* vertices = reinterpret_cast<const float*>(buffer.data());
  constexpr int kStride = 4;  // x, y, z, colour: four floats' worth a vertex
  for (int q = 0; q < quads; ++q) {
    const float* v = vertices + static_cast<std::ptrdiff_t>(q * 4 * kStride);
    const int x0 = x + static_cast<int>(v[0]) * scale, y0 = y + static_cast<int>(v[1]) * scale;
    const int x1 = x + static_cast<int>(v[2 * kStride]) * scale,
              y1 = y + static_cast<int>(v[2 * kStride + 1]) * scale;
    for (int py = std::max(y0, 0); py < std::min(y1, image.height); ++py)
      for (int px = std::max(x0, 0); px < std::min(x1, image.width); ++px) {
        std::uint8_t* p = &image.rgba[u((py * image.width + px) * 4)];
        p[0] = p[1] = p[2] = 40;
        p[3] = 255;
      }
  }
}

int text_width(const std::string& text) {
  return stb_easy_font_width(const_cast<char*>(text.c_str()));
}

}  // namespace

Image blendshape_sheet(const avatar::Avatar& avatar, const SheetOptions& options) {
  if (options.tile < 64 || options.tile > 1024)
    fail("contact sheet: tile size {} is outside [64, 1024]", options.tile);
  const int tiles = face::kBlendShapeCount + 1;
  if (options.columns < 1 || options.columns > tiles)
    fail("contact sheet: {} columns is outside [1, {}]", options.columns, tiles);
  // Each tile is the middle of a frame twice its size, centred on the face in the face shot.
  const int zoom = options.shot == Shot::face ? 2 : 1;
  RenderOptions render;
  render.width = render.height = options.tile * zoom;
  render.shot = options.shot;
  render.floor = false;
  AvatarRenderer renderer(avatar, render);

  const int rows = (tiles + options.columns - 1) / options.columns;
  const int cell_height = options.tile + kLabelHeight;
  Image sheet;
  sheet.width = options.columns * options.tile;
  sheet.height = rows * cell_height;
  sheet.rgba.assign(u(sheet.width * sheet.height * 4), 255);

  int left = 0, top = 0;  // of the tile in the frame
  if (zoom > 1) {
    const avatar::AvatarFrame rest = avatar::rest_frame(avatar);
    Eigen::Vector3f centre = rest.world[u(avatar.humanoid.require(motion::Bone::head))].translation();
    if (avatar.humanoid.left_eye >= 0 && avatar.humanoid.right_eye >= 0)
      centre = 0.5f * (rest.world[u(avatar.humanoid.left_eye)].translation() +
                       rest.world[u(avatar.humanoid.right_eye)].translation());
    // The eyes two fifths of the way down the tile.
    const Eigen::Vector2f pixel = renderer.camera().project(centre, render.width, render.height);
    left = std::clamp(static_cast<int>(pixel.x()) - options.tile / 2, 0, render.width - options.tile);
    top = std::clamp(static_cast<int>(pixel.y()) - options.tile * 2 / 5, 0,
                     render.height - options.tile);
  }
  // Labels at twice the font's size when the longest fits a tile so, else at its own size.
  int longest = 0;
  for (int t = 0; t < face::kBlendShapeCount; ++t)
    longest = std::max(longest, text_width(std::string(face::name(static_cast<face::BlendShape>(t)))));
  const int scale = 2 * longest <= options.tile - 4 ? 2 : 1;
  std::vector<std::uint8_t> rgba(renderer.frame_bytes());
  std::vector<avatar::PosedMesh> posed;
  for (int tile = 0; tile < tiles; ++tile) {
    avatar::AvatarFrame frame = avatar::rest_frame(avatar);
    std::string label = "rest";
    if (tile > 0) {
      const std::string_view name = face::name(static_cast<face::BlendShape>(tile - 1));
      label = std::string(name);
      bool found = false;
      for (std::size_t m = 0; m < avatar.meshes.size(); ++m)
        for (std::size_t t = 0; t < avatar.meshes[m].target_names.size(); ++t)
          if (lower(avatar.meshes[m].target_names[t]) == lower(name)) {
            frame.weights[m][t] = 1.0f;
            found = true;
          }
      if (!found) label += " (missing)";
    }
    avatar::pose_meshes(avatar, frame, posed);
    renderer.render(frame, posed, rgba);
    const int x0 = (tile % options.columns) * options.tile;
    const int y0 = (tile / options.columns) * cell_height;
    // The renderer's rows come bottom first.
    for (int y = 0; y < options.tile; ++y)
      std::copy_n(&rgba[u(((render.height - 1 - (top + y)) * render.width + left) * 4)],
                  options.tile * 4, &sheet.rgba[u(((y0 + y) * sheet.width + x0) * 4)]);
    draw_text(sheet, x0 + std::max(2, (options.tile - scale * text_width(label)) / 2),
              y0 + options.tile + (scale == 2 ? 4 : 8), label, scale);
  }
  return sheet;
}

}  // namespace orate::render
