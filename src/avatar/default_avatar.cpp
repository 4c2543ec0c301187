// The built-in avatar: the generated parts assembled into an Avatar; see default_avatar.hpp.
#include "orate/avatar/default_avatar.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "generator/generator.hpp"
#include "orate/avatar/glb_writer.hpp"
#include "gltf_internal.hpp"
#include "orate/face/arkit.hpp"
#include "orate/motion/default_skeleton.hpp"

namespace orate::avatar {
namespace {

using generator::Part;
using generator::Vec2;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

using Rgb = Eigen::Vector3f;  // sRGB, 0-255

Rgb mix(const Rgb& a, const Rgb& b, float t) { return a + (b - a) * std::clamp(t, 0.0f, 1.0f); }

Texture texture(std::string name, int size, const std::function<Rgb(float, float)>& colour) {
  Texture t;
  t.name = std::move(name);
  t.mime_type = "image/png";
  t.width = t.height = size;
  t.rgba.resize(u(size * size * 4));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const Rgb c = colour((static_cast<float>(x) + 0.5f) / static_cast<float>(size),
                           (static_cast<float>(y) + 0.5f) / static_cast<float>(size));
      std::uint8_t* px = &t.rgba[u((y * size + x) * 4)];
      for (int k = 0; k < 3; ++k)
        px[k] = static_cast<std::uint8_t>(std::lround(std::clamp(c[k], 0.0f, 255.0f)));
      px[3] = 255;
    }
  return t;
}

// The skin with the head's paint: lips and the inside of the mouth, brows and lash lines.
Texture skin_texture(const std::vector<Vec2>& paint) {
  const Rgb skin(226, 174, 142), lip(184, 96, 92), brow(74, 50, 40);
  const int n = generator::kSkinPaintSize;
  return texture("skin", n, [&](float x, float y) {
    const Vec2& p = paint[u(std::min(static_cast<int>(y * static_cast<float>(n)), n - 1) * n +
                            std::min(static_cast<int>(x * static_cast<float>(n)), n - 1))];
    return mix(mix(skin, lip, p.x()), brow, p.y());
  });
}

// Three flat colours a row, two rows (generator::atlas): shirt, trousers, shoes; soles, hair.
Texture clothing_texture() {
  return texture("clothing", 96, [](float x, float y) {
    const std::array<Rgb, 6> blocks = {Rgb(46, 112, 134), Rgb(48, 54, 70),  Rgb(236, 234, 228),
                                       Rgb(58, 58, 62),   Rgb(64, 44, 34),  Rgb(64, 44, 34)};
    return blocks[u(std::min(static_cast<int>(x * 3.0f), 2) + 3 * (y < 0.5f ? 0 : 1))];
  });
}

// The eye atlas: the front hemisphere of an eyeball (iris and pupil in the middle) in the top left
// square, flat teeth, tongue and gum colours in the others.
Texture eyes_texture() {
  return texture("eyes", 256, [](float x, float y) {
    if (x >= 0.5f) return y < 0.5f ? Rgb(236, 232, 218) : Rgb(112, 40, 46);
    if (y >= 0.5f) return Rgb(204, 104, 110);
    // Polar angle from the gaze axis, as the eyeballs' texture coordinates map it.
    const float r = std::hypot(x - generator::atlas::kIrisCentre.x(),
                               y - generator::atlas::kIrisCentre.y());
    const float polar = r / generator::atlas::kIrisRadius * 1.5707964f;
    const Rgb sclera(240, 237, 230), iris_in(120, 150, 170), iris_out(58, 86, 112),
        pupil(14, 14, 18), ring(34, 46, 60);
    if (polar < 0.2f) return pupil;
    if (polar < 0.5f) return mix(iris_in, iris_out, (polar - 0.2f) / 0.3f);
    if (polar < 0.56f) return mix(ring, sclera, (polar - 0.5f) / 0.06f);
    return sclera;
  });
}

Material material(std::string name, int texture, float roughness) {
  Material m;
  m.name = std::move(name);
  m.base_color_texture = texture;
  m.metallic_factor = 0.0f;
  m.roughness_factor = roughness;
  return m;
}

// The normals of a primitive after each target, as deltas from its rest normals.
void add_normal_deltas(Primitive& primitive) {
  const std::vector<Vec3> rest = generator::mesh_normals(primitive.positions, primitive.indices);
  for (MorphTarget& target : primitive.targets) {
    if (std::all_of(target.position_deltas.begin(), target.position_deltas.end(),
                    [](const Vec3& d) { return d.isZero(); }))
      continue;
    std::vector<Vec3> moved = primitive.positions;
    for (std::size_t v = 0; v < moved.size(); ++v) moved[v] += target.position_deltas[v];
    const std::vector<Vec3> normals = generator::mesh_normals(moved, primitive.indices);
    target.normal_deltas.resize(moved.size());
    for (std::size_t v = 0; v < moved.size(); ++v) {
      const Vec3 d = normals[v] - rest[v];
      target.normal_deltas[v] = d.squaredNorm() > 1e-8f ? d : Vec3::Zero();
    }
  }
}

Primitive primitive(Part part, int material) {
  Primitive p;
  p.positions = std::move(part.mesh.positions);
  p.normals = std::move(part.mesh.normals);
  p.uvs = std::move(part.uvs);
  p.joints = std::move(part.skin.joints);
  p.weights = std::move(part.skin.weights);
  p.indices = std::move(part.mesh.indices);
  p.material = material;
  for (auto& deltas : part.targets) p.targets.push_back({std::move(deltas), {}});
  if (!p.targets.empty()) add_normal_deltas(p);
  return p;
}

}  // namespace

Avatar generate_default_avatar() {
  const generator::Rig rig(motion::default_skeleton());
  Avatar avatar;
  avatar.source = "built-in avatar";
  avatar.generator = "orate built-in avatar " + default_avatar_fingerprint();
  const int joints = rig.skeleton.size();
  for (int j = 0; j < joints; ++j) {
    const motion::Joint& joint = rig.skeleton.joint(j);
    Node node;
    node.name = joint.name;
    node.parent = joint.parent;
    node.translation = joint.offset.cast<float>();
    node.rotation = rig.rest[u(j)];
    avatar.nodes.push_back(node);
    if (joint.parent >= 0) avatar.nodes[u(joint.parent)].children.push_back(j);
  }
  avatar.scene_roots.push_back(0);

  Skin skin;
  skin.name = "Armature";
  skin.skeleton = 0;
  for (int j = 0; j < joints; ++j) {
    skin.joints.push_back(j);
    skin.inverse_bind_matrices.push_back(rig.frame[u(j)].inverse().matrix());
  }
  avatar.skins.push_back(std::move(skin));


  std::vector<std::string> target_names;
  for (int t = 0; t < face::kBlendShapeCount; ++t)
    target_names.emplace_back(face::name(static_cast<face::BlendShape>(t)));
  const auto add_mesh = [&](std::string name, std::vector<Primitive> primitives, bool targets) {
    Node node;
    node.name = name;
    node.mesh = static_cast<int>(avatar.meshes.size());
    const int index = static_cast<int>(avatar.nodes.size());
    avatar.nodes.push_back(node);
    avatar.scene_roots.push_back(index);
    Mesh mesh;
    mesh.name = std::move(name);
    mesh.node = index;
    mesh.skin = 0;
    mesh.primitives = std::move(primitives);
    if (targets) {
      mesh.target_names = target_names;
      mesh.default_weights.assign(target_names.size(), 0.0f);
    }
    avatar.meshes.push_back(std::move(mesh));
  };
  generator::BodyParts body = generator::make_body(rig);
  generator::HeadParts head = generator::make_head(rig);
  avatar.textures = {skin_texture(head.skin_paint), clothing_texture(), eyes_texture()};
  avatar.materials = {material("skin", 0, 0.55f), material("clothing", 1, 0.8f),
                      material("eyes", 2, 0.25f)};
  add_mesh("Body",
           {primitive(std::move(body.clothing), generator::kClothing),
            primitive(std::move(body.hands), generator::kSkin)},
           false);
  add_mesh("Head",
           {primitive(std::move(head.skin), generator::kSkin),
            primitive(std::move(head.mouth), generator::kEyes)},
           true);
  add_mesh("Eyes", {primitive(std::move(head.eyes), generator::kEyes)}, true);
  map_humanoid_by_names(avatar);
  return avatar;
}

std::string default_avatar_fingerprint() {
  return std::to_string(kDefaultAvatarVersion) + "-" + ORATE_AVATAR_GENERATOR_HASH;
}

void write_default_avatar(const std::filesystem::path& path) {
  const Avatar avatar = generate_default_avatar();
  write_avatar_glb(avatar, path, {.generator = avatar.generator});
}

}  // namespace orate::avatar
