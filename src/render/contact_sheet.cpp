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

bool has_target(const avatar::Avatar& avatar, const std::string& name) {
  for (const avatar::Mesh& mesh : avatar.meshes)
    for (const std::string& target : mesh.target_names)
      if (lower(target) == lower(name)) return true;
  return false;
}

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

ContactSheet::ContactSheet(int tile_width, int tile_height, int columns,
                           std::vector<std::string> labels)
    : tile_width_(tile_width), tile_height_(tile_height), columns_(columns), labels_(std::move(labels)) {
  if (tile_width < 16 || tile_width > 4096 || tile_height < 16 || tile_height > 4096)
    fail("contact sheet: tiles of {}x{} pixels are outside [16, 4096]", tile_width, tile_height);
  const int tiles = static_cast<int>(labels_.size());
  if (tiles == 0) fail("contact sheet: nothing to show");
  if (columns < 1 || columns > tiles)
    fail("contact sheet: {} columns is outside [1, {}]", columns, tiles);
  int longest = 0;
  for (const std::string& label : labels_) longest = std::max(longest, text_width(label));
  scale_ = 2 * longest <= tile_width - 4 ? 2 : 1;
  const int rows = (tiles + columns - 1) / columns;
  image_.width = columns * tile_width;
  image_.height = rows * (tile_height + kLabelHeight);
  image_.rgba.assign(u(image_.width * image_.height * 4), 255);
}

void ContactSheet::place(int index, std::span<const std::uint8_t> frame, int frame_width,
                         int frame_height, int left, int top) {
  left = std::clamp(left, 0, std::max(0, frame_width - tile_width_));
  top = std::clamp(top, 0, std::max(0, frame_height - tile_height_));
  const int width = std::min(tile_width_, frame_width), height = std::min(tile_height_, frame_height);
  const int x0 = (index % columns_) * tile_width_;
  const int y0 = (index / columns_) * (tile_height_ + kLabelHeight);
  for (int y = 0; y < height; ++y)
    std::copy_n(&frame[u(((frame_height - 1 - (top + y)) * frame_width + left) * 4)], width * 4,
                &image_.rgba[u(((y0 + y) * image_.width + x0) * 4)]);
  const std::string& label = labels_[u(index)];
  draw_text(image_, x0 + std::max(2, (tile_width_ - scale_ * text_width(label)) / 2),
            y0 + tile_height_ + (scale_ == 2 ? 4 : 8), label, scale_);
}

Image blendshape_sheet(const avatar::Avatar& avatar, const SheetOptions& options) {
  if (options.tile < 64 || options.tile > 1024)
    fail("contact sheet: tile size {} is outside [64, 1024]", options.tile);
  const int tiles = face::kBlendShapeCount + 1;
  // Each tile is the middle of a frame twice its size, centred on the face in the face shot.
  const int zoom = options.shot == Shot::face ? 2 : 1;
  RenderOptions render;
  render.width = render.height = options.tile * zoom;
  render.shot = options.shot;
  render.floor = false;
  AvatarRenderer renderer(avatar, render);

  int left = 0, top = 0;  // of the tile in the frame
  if (zoom > 1) {
    const avatar::AvatarFrame rest = avatar::rest_frame(avatar);
    Eigen::Vector3f centre = rest.world[u(avatar.humanoid.require(motion::Bone::head))].translation();
    if (avatar.humanoid.left_eye >= 0 && avatar.humanoid.right_eye >= 0)
      centre = 0.5f * (rest.world[u(avatar.humanoid.left_eye)].translation() +
                       rest.world[u(avatar.humanoid.right_eye)].translation());
    // The eyes two fifths of the way down the tile.
    const Eigen::Vector2f pixel = renderer.camera().project(centre, render.width, render.height);
    left = static_cast<int>(pixel.x()) - options.tile / 2;
    top = static_cast<int>(pixel.y()) - options.tile * 2 / 5;
  }
  std::vector<std::string> labels{"rest"};
  for (int t = 0; t < face::kBlendShapeCount; ++t) {
    const std::string name(face::name(static_cast<face::BlendShape>(t)));
    labels.push_back(has_target(avatar, name) ? name : name + " (missing)");
  }
  ContactSheet sheet(options.tile, options.tile, options.columns, labels);
  std::vector<std::uint8_t> rgba(renderer.frame_bytes());
  std::vector<avatar::PosedMesh> posed;
  for (int tile = 0; tile < tiles; ++tile) {
    avatar::AvatarFrame frame = avatar::rest_frame(avatar);
    if (tile > 0) {
      const std::string name(face::name(static_cast<face::BlendShape>(tile - 1)));
      for (std::size_t m = 0; m < avatar.meshes.size(); ++m)
        for (std::size_t t = 0; t < avatar.meshes[m].target_names.size(); ++t)
          if (lower(avatar.meshes[m].target_names[t]) == lower(name)) frame.weights[m][t] = 1.0f;
    }
    avatar::pose_meshes(avatar, frame, posed);
    renderer.render(frame, posed, rgba);
    sheet.place(tile, rgba, render.width, render.height, left, top);
  }
  return sheet.image();
}

}  // namespace orate::render
