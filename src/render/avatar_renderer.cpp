// The shaded avatar renderer; see avatar_renderer.hpp and docs/render.md.
#include "orate/render/avatar_renderer.hpp"

#include <epoxy/gl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "orate/core/error.hpp"
#include "orate/render/gl_context.hpp"

namespace orate::render {
namespace {

using Vec3 = Eigen::Vector3f;

// Lights in world space (glTF avatars face +Z, the camera looks down -Z): directions point
// towards the light. A warm key from the camera's upper right, a cool fill from the left, a rim
// from behind that outlines the silhouette, over a sky/ground hemisphere.
constexpr std::array<float, 3> kKeyDirection{0.45f, 0.6f, 0.66f};
constexpr std::array<float, 3> kKeyColor{2.3f, 2.15f, 1.95f};
constexpr std::array<float, 3> kFillDirection{-0.75f, 0.2f, 0.6f};
constexpr std::array<float, 3> kFillColor{0.42f, 0.47f, 0.58f};
constexpr std::array<float, 3> kRimDirection{-0.25f, 0.55f, -0.8f};
constexpr std::array<float, 3> kRimColor{1.6f, 1.6f, 1.7f};
constexpr std::array<float, 3> kSkyColor{0.42f, 0.45f, 0.52f};
constexpr std::array<float, 3> kGroundColor{0.22f, 0.2f, 0.19f};

constexpr const char* kAvatarVertex = R"(#version 450 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
uniform mat4 view_projection;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
void main() {
  v_world = position;
  v_normal = normal;
  v_uv = uv;
  gl_Position = view_projection * vec4(position, 1.0);
}
)";

constexpr const char* kAvatarFragment = R"(#version 450 core
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
uniform sampler2D base_texture;
uniform bool has_texture;
uniform vec4 base_factor;
uniform float alpha_cutoff;
uniform float roughness;
uniform vec3 camera_position;
uniform vec3 key_direction, key_color, fill_direction, fill_color, rim_direction, rim_color;
uniform vec3 sky_color, ground_color;
out vec4 color;

// Narkowicz's fit of the ACES filmic curve: highlights roll off instead of clipping.
vec3 tone_map(vec3 x) {
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}
// The sRGB curve from three square roots (a fit within 0.5% of it above its linear toe): on
// llvmpipe three pow() calls per pixel cost more than the rest of the lighting.
vec3 to_srgb(vec3 c) {
  vec3 s1 = sqrt(c), s2 = sqrt(s1), s3 = sqrt(s2);
  return mix(12.92 * c, 0.585122381 * s1 + 0.783140355 * s2 - 0.368262736 * s3,
             step(0.0031308, c));
}
// Wrapped diffuse: light reaches a little past the terminator, as it does through skin and cloth.
float wrap(vec3 n, vec3 l) { return max((dot(n, l) + 0.25) / 1.25, 0.0); }

void main() {
  vec4 base = base_factor;
  if (has_texture) base *= texture(base_texture, v_uv);  // sRGB texture: decoded to linear
#ifdef ALPHA_MASK
  if (base.a < alpha_cutoff) discard;
#endif
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(camera_position - v_world);
  vec3 light = mix(ground_color, sky_color, 0.5 + 0.5 * n.y);
  light += key_color * wrap(n, key_direction) + fill_color * wrap(n, fill_direction);
  float facing = 1.0 - max(dot(n, v), 0.0);
  light += rim_color * (facing * facing * facing) * max(dot(n, rim_direction) + 0.3, 0.0);
  // Blinn-Phong highlight of a dielectric (4% reflectance), sharper for smoother materials.
  float r = clamp(roughness, 0.08, 1.0);
  float shininess = clamp(2.0 / (r * r * r * r) - 2.0, 4.0, 512.0);
  vec3 h = normalize(key_direction + v);
  float highlight = pow(max(dot(n, h), 0.0), shininess) * (shininess + 8.0) / 25.0;
  vec3 linear = base.rgb * light + 0.04 * highlight * key_color * step(0.0, dot(n, key_direction));
  color = vec4(to_srgb(tone_map(linear)), base.a);
}
)";

// The depth pre-pass: depth only, so the shading pass runs once per visible pixel.
constexpr const char* kDepthFragment = R"(#version 450 core
void main() {}
)";

// The floor is a shadow catcher: invisible but for a soft contact shadow under the feet and legs
// and a broad one under the body, so it sits on a plain colour and on an image alike.
constexpr const char* kFloorVertex = R"(#version 450 core
layout(location = 0) in vec3 position;
uniform mat4 view_projection;
out vec3 v_world;
void main() {
  v_world = position;
  gl_Position = view_projection * vec4(position, 1.0);
}
)";

constexpr const char* kFloorFragment = R"(#version 450 core
in vec3 v_world;
uniform vec3 center;
uniform float floor_height;
uniform vec4 occluders[8];  // xyz: a point of the body, w: its radius
uniform int occluder_count;
out vec4 color;
void main() {
  float shade = 0.0;
  for (int i = 0; i < occluder_count; ++i) {
    float h = max(occluders[i].y - floor_height, 0.0);
    float spread = occluders[i].w + 0.5 * h;
    vec2 d = v_world.xz - occluders[i].xz;
    shade += 0.5 * exp(-h / 0.3) * exp(-dot(d, d) / (2.0 * spread * spread));
  }
  float fade = 1.0 - smoothstep(0.7, 1.1, length(v_world.xz - center.xz));
  color = vec4(0.0, 0.0, 0.0, min(shade, 0.7) * fade);
}
)";

// A background image covering the frame.
constexpr const char* kBackgroundVertex = R"(#version 450 core
out vec2 v_uv;
void main() {
  vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  v_uv = corner;
  gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
)";

constexpr const char* kBackgroundFragment = R"(#version 450 core
in vec2 v_uv;
uniform sampler2D image;
uniform vec2 image_scale;  // cover fit: the part of the image the frame shows
out vec4 color;
void main() {
  vec2 uv = (v_uv - 0.5) * image_scale + 0.5;
  color = vec4(texture(image, vec2(uv.x, 1.0 - uv.y)).rgb, 1.0);
}
)";

// FXAA (after Lottes' idea), cut down for llvmpipe, where every texture fetch costs: the luma of
// the pixel and its four neighbours (unfiltered fetches) finds the edges; only there, two
// filtered fetches along the edge's direction blend across it.
constexpr const char* kFxaaFragment = R"(#version 450 core
uniform sampler2D scene;
uniform vec2 texel;
out vec4 color;
float luma(vec3 c) { return dot(c, vec3(0.299, 0.587, 0.114)); }
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  ivec2 last = textureSize(scene, 0) - 1;  // fetches past the frame's border read nothing
  vec3 middle = texelFetch(scene, p, 0).rgb;
  float l = luma(middle);
  float n = luma(texelFetch(scene, min(p + ivec2(0, 1), last), 0).rgb);
  float s = luma(texelFetch(scene, max(p - ivec2(0, 1), ivec2(0)), 0).rgb);
  float e = luma(texelFetch(scene, min(p + ivec2(1, 0), last), 0).rgb);
  float w = luma(texelFetch(scene, max(p - ivec2(1, 0), ivec2(0)), 0).rgb);
  float low = min(l, min(min(n, s), min(e, w)));
  float high = max(l, max(max(n, s), max(e, w)));
  if (high - low < max(0.06, high * 0.15)) {
    color = vec4(middle, 1.0);
    return;
  }
  // The luma gradient points across the edge; blend along the edge, perpendicular to it.
  vec2 across = vec2(e - w, n - s);
  vec2 along = normalize(vec2(-across.y, across.x) + vec2(1e-4, 0.0));
  vec2 uv = gl_FragCoord.xy * texel;
  // Half a pixel across the edge too, so the two filtered fetches mix both of its sides.
  vec2 step = (along * 0.5 + normalize(across + vec2(1e-4, 0.0)) * 0.25) * texel;
  vec3 blend = 0.5 * (texture(scene, uv + step).rgb + texture(scene, uv - step).rgb);
  color = vec4(mix(middle, blend, 0.75), 1.0);
}
)";

GLuint compile(GLenum kind, const char* source, const char* name) {
  const GLuint shader = glCreateShader(kind);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::string log(2048, '\0');
    glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
    glDeleteShader(shader);
    fail("OpenGL: the {} shader does not compile: {}", name, log.c_str());
  }
  return shader;
}

// `define` (e.g. "#define ALPHA_MASK") goes after the fragment shader's #version line.
GLuint link(const char* vertex, const char* fragment, const char* name, const char* define = "") {
  std::string source = fragment;
  source.insert(source.find('\n') + 1, std::string(define) + "\n");
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex, name);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, source.c_str(), name);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::string log(2048, '\0');
    glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), nullptr, log.data());
    glDeleteProgram(program);
    fail("OpenGL: the {} shaders do not link: {}", name, log.c_str());
  }
  return program;
}

// A texture with mipmaps; material textures repeat, a background image clamps at its edges.
GLuint upload_texture(const std::uint8_t* rgba, int width, int height, bool srgb, bool repeat) {
  GLuint texture = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &texture);
  const int levels = 1 + static_cast<int>(std::floor(std::log2(std::max(width, height))));
  glTextureStorage2D(texture, levels, srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8, width, height);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(texture, 0, 0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
  glGenerateTextureMipmap(texture);
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  const GLint wrap = repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  glTextureParameteri(texture, GL_TEXTURE_WRAP_S, wrap);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_T, wrap);
  return texture;
}

void set(GLuint program, const char* name, const std::array<float, 3>& v, bool normalize = false) {
  Vec3 value(v[0], v[1], v[2]);
  if (normalize) value.normalize();
  glProgramUniform3fv(program, glGetUniformLocation(program, name), 1, value.data());
}

// Smooth normals of a posed primitive that has none in the file.
void smooth_normals(const std::vector<Vec3>& positions, const std::vector<std::uint32_t>& indices,
                    std::vector<Vec3>& normals) {
  normals.assign(positions.size(), Vec3::Zero());
  for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
    const Vec3& a = positions[indices[i]];
    const Vec3 face = (positions[indices[i + 1]] - a).cross(positions[indices[i + 2]] - a);
    for (std::size_t k = 0; k < 3; ++k) normals[indices[i + k]] += face;
  }
  for (Vec3& n : normals) n = n.squaredNorm() > 0.0f ? n.normalized() : Vec3::UnitY();
}

}  // namespace

std::optional<Antialias> antialias_named(std::string_view name) {
  if (name == "off") return Antialias::none;
  if (name == "fxaa") return Antialias::fxaa;
  if (name == "msaa") return Antialias::msaa;
  return std::nullopt;
}

void check(const RenderOptions& options) {
  if (options.width < 16 || options.width > 7680)
    fail("render: width {} is out of range [16, 7680]", options.width);
  if (options.height < 16 || options.height > 4320)
    fail("render: height {} is out of range [16, 4320]", options.height);
  const double aspect = static_cast<double>(options.width) / options.height;
  if (!(aspect > 0.1 && aspect < 10.0))
    fail("render: a {}x{} frame is too narrow or too wide (its aspect, width / height, "
         "must be between 0.1 and 10)", options.width, options.height);
  if (!options.background.allFinite() || options.background.minCoeff() < 0.0f ||
      options.background.maxCoeff() > 1.0f)
    fail("render: the background colour is outside [0, 1]");
  if (options.background_image) {
    const Image& image = *options.background_image;
    if (image.width <= 0 || image.height <= 0 ||
        image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
      fail("render: the background image is empty or its pixels do not match its size");
    if (image.width > kMaxImageSide || image.height > kMaxImageSide)
      fail("render: the background image is {}x{}, larger than {} pixels a side; scale it down",
           image.width, image.height, kMaxImageSide);
  }
}

struct AvatarRenderer::State {
  const avatar::Avatar& avatar;
  RenderOptions options;
  Camera camera;
  Framebuffer target;
  std::optional<Framebuffer> smoothed;  // FXAA's output
  // The avatar's shading: opaque and blended materials, and alpha-masked ones (a shader that may
  // discard turns off llvmpipe's early depth test, so only masked materials get it).
  GLuint avatar_program = 0, masked_program = 0, depth_program = 0;
  GLuint floor_program = 0, background_program = 0, fxaa_program = 0;
  struct Part {
    int mesh = 0, primitive = 0;
    GLuint vao = 0, dynamic = 0, uvs = 0, indices = 0;
    GLsizei index_count = 0;
  };
  std::vector<Part> parts;  // opaque and masked first, then blended
  std::vector<GLuint> textures;  // per avatar texture; 0 when no material uses it as base colour
  GLuint floor_vao = 0, floor_buffer = 0, empty_vao = 0, background_texture = 0;
  std::vector<int> occluder_nodes;
  std::vector<float> upload;  // interleaved position + normal of one primitive
  std::vector<Vec3> normals;

  State(const avatar::Avatar& a, const RenderOptions& o)
      : avatar(a),
        options(o),
        camera(frame_shot(a, o.shot, static_cast<double>(o.width) / o.height)),
        target(o.width, o.height, o.antialias == Antialias::msaa ? 4 : 1) {
    if (o.antialias == Antialias::fxaa) smoothed.emplace(o.width, o.height, 1);
  }
};

namespace {

// FXAA over the avatar's part of the frame (the rest is a flat background or an image, with no
// geometric edges), written over those pixels of `rgba`.
void smooth_edges(AvatarRenderer::State& s, const std::vector<avatar::PosedMesh>& posed,
                  std::span<std::uint8_t> rgba) {
  Eigen::AlignedBox3f box;
  for (const avatar::PosedMesh& mesh : posed)
    for (const avatar::PosedPrimitive& primitive : mesh.primitives)
      for (const Vec3& p : primitive.positions) box.extend(p);
  if (box.isEmpty()) return;
  const int width = s.options.width, height = s.options.height;
  float x0 = static_cast<float>(width), y0 = static_cast<float>(height), x1 = 0.0f, y1 = 0.0f;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector2f p = s.camera.project(box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(corner)), width, height);
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  // To OpenGL's bottom-up pixels, two pixels wider for the blend's reach.
  const int left = std::clamp(static_cast<int>(std::floor(x0)) - 2, 0, width);
  const int right = std::clamp(static_cast<int>(std::ceil(x1)) + 2, 0, width);
  const int bottom = std::clamp(height - static_cast<int>(std::ceil(y1)) - 2, 0, height);
  const int top = std::clamp(height - static_cast<int>(std::floor(y0)) + 2, 0, height);
  if (right <= left || top <= bottom) return;
  s.smoothed->bind();
  glEnable(GL_SCISSOR_TEST);
  glScissor(left, bottom, right - left, top - bottom);
  glUseProgram(s.fxaa_program);
  glBindTextureUnit(0, s.target.color_texture());
  glBindVertexArray(s.empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDisable(GL_SCISSOR_TEST);
  s.smoothed->read_rgba_region(left, bottom, right - left, top - bottom, rgba);
}

}  // namespace

AvatarRenderer::AvatarRenderer(const avatar::Avatar& avatar, const RenderOptions& options) {
  check(options);
  state_ = std::make_unique<State>(avatar, options);
  State& s = *state_;
  s.avatar_program = link(kAvatarVertex, kAvatarFragment, "avatar");
  s.masked_program = link(kAvatarVertex, kAvatarFragment, "avatar", "#define ALPHA_MASK");
  s.depth_program = link(kAvatarVertex, kDepthFragment, "depth");
  s.floor_program = link(kFloorVertex, kFloorFragment, "floor");
  s.background_program = link(kBackgroundVertex, kBackgroundFragment, "background");
  if (s.smoothed) {
    s.fxaa_program = link(kBackgroundVertex, kFxaaFragment, "FXAA");
    const float texel[2] = {1.0f / static_cast<float>(options.width),
                            1.0f / static_cast<float>(options.height)};
    glProgramUniform2fv(s.fxaa_program, glGetUniformLocation(s.fxaa_program, "texel"), 1, texel);
  }

  s.textures.assign(avatar.textures.size(), 0);
  for (const avatar::Material& material : avatar.materials) {
    const int t = material.base_color_texture;
    if (t < 0 || static_cast<std::size_t>(t) >= avatar.textures.size() || s.textures[static_cast<std::size_t>(t)]) continue;
    const avatar::Texture& texture = avatar.textures[static_cast<std::size_t>(t)];
    if (texture.rgba.empty()) continue;  // loaded without decoding: the factor alone
    s.textures[static_cast<std::size_t>(t)] = upload_texture(texture.rgba.data(), texture.width, texture.height, true, true);
  }

  auto blended = [&](const avatar::Primitive& p) {
    return p.material >= 0 && avatar.materials[static_cast<std::size_t>(p.material)].alpha_mode == avatar::AlphaMode::blend;
  };
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t m = 0; m < avatar.meshes.size(); ++m)
      for (std::size_t p = 0; p < avatar.meshes[m].primitives.size(); ++p) {
        const avatar::Primitive& primitive = avatar.meshes[m].primitives[p];
        if (blended(primitive) != (pass == 1) || primitive.indices.empty()) continue;
        State::Part part;
        part.mesh = static_cast<int>(m);
        part.primitive = static_cast<int>(p);
        part.index_count = static_cast<GLsizei>(primitive.indices.size());
        glCreateVertexArrays(1, &part.vao);
        glCreateBuffers(1, &part.dynamic);
        glNamedBufferData(part.dynamic, static_cast<GLsizeiptr>(primitive.vertex_count() * 6 * sizeof(float)), nullptr, GL_STREAM_DRAW);
        std::vector<avatar::Vec2> uvs = primitive.uvs;
        uvs.resize(primitive.vertex_count(), avatar::Vec2::Zero());
        glCreateBuffers(1, &part.uvs);
        glNamedBufferData(part.uvs, static_cast<GLsizeiptr>(uvs.size() * sizeof(avatar::Vec2)), uvs.data(), GL_STATIC_DRAW);
        glCreateBuffers(1, &part.indices);
        glNamedBufferData(part.indices, static_cast<GLsizeiptr>(primitive.indices.size() * sizeof(std::uint32_t)), primitive.indices.data(), GL_STATIC_DRAW);
        glVertexArrayVertexBuffer(part.vao, 0, part.dynamic, 0, 6 * sizeof(float));
        glVertexArrayVertexBuffer(part.vao, 1, part.uvs, 0, sizeof(avatar::Vec2));
        glVertexArrayElementBuffer(part.vao, part.indices);
        for (GLuint a = 0; a < 3; ++a) glEnableVertexArrayAttrib(part.vao, a);
        glVertexArrayAttribFormat(part.vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
        glVertexArrayAttribFormat(part.vao, 1, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float));
        glVertexArrayAttribFormat(part.vao, 2, 2, GL_FLOAT, GL_FALSE, 0);
        glVertexArrayAttribBinding(part.vao, 0, 0);
        glVertexArrayAttribBinding(part.vao, 1, 0);
        glVertexArrayAttribBinding(part.vao, 2, 1);
        s.parts.push_back(part);
      }

  // The floor: a square around the avatar's feet, as large as the shadows it catches.
  const auto rest = avatar.rest_world_transforms();
  const Vec3 hips = rest[static_cast<std::size_t>(avatar.humanoid.require(motion::Bone::hips))].translation();
  const float y = s.camera.floor_height, r = 1.2f;
  const float quad[] = {hips.x() - r, y, hips.z() - r, hips.x() + r, y, hips.z() - r,
                        hips.x() - r, y, hips.z() + r, hips.x() + r, y, hips.z() + r};
  glCreateVertexArrays(1, &s.floor_vao);
  glCreateBuffers(1, &s.floor_buffer);
  glNamedBufferData(s.floor_buffer, sizeof(quad), quad, GL_STATIC_DRAW);
  glVertexArrayVertexBuffer(s.floor_vao, 0, s.floor_buffer, 0, 3 * sizeof(float));
  glEnableVertexArrayAttrib(s.floor_vao, 0);
  glVertexArrayAttribFormat(s.floor_vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(s.floor_vao, 0, 0);
  glCreateVertexArrays(1, &s.empty_vao);
  // What casts the contact shadow: hips (a broad one), knees, ankles and toes.
  using motion::Bone;
  for (Bone bone : {Bone::hips, Bone::left_lower_leg, Bone::right_lower_leg, Bone::left_foot,
                    Bone::right_foot, Bone::left_toes, Bone::right_toes})
    if (auto node = avatar.humanoid.find(bone)) s.occluder_nodes.push_back(*node);

  if (options.background_image) {
    const Image& image = *options.background_image;
    s.background_texture = upload_texture(image.rgba.data(), image.width, image.height, false, false);
    const float frame_aspect = static_cast<float>(options.width) / static_cast<float>(options.height);
    const float image_aspect = static_cast<float>(image.width) / static_cast<float>(image.height);
    const float scale[2] = {std::min(1.0f, frame_aspect / image_aspect),
                            std::min(1.0f, image_aspect / frame_aspect)};
    glProgramUniform2fv(s.background_program, glGetUniformLocation(s.background_program, "image_scale"), 1, scale);
  }
  glProgramUniform3fv(s.floor_program, glGetUniformLocation(s.floor_program, "center"), 1, hips.data());
  glProgramUniform1f(s.floor_program, glGetUniformLocation(s.floor_program, "floor_height"), y);

  for (GLuint a : {s.avatar_program, s.masked_program}) {
    set(a, "key_direction", kKeyDirection, true);
    set(a, "key_color", kKeyColor);
    set(a, "fill_direction", kFillDirection, true);
    set(a, "fill_color", kFillColor);
    set(a, "rim_direction", kRimDirection, true);
    set(a, "rim_color", kRimColor);
    set(a, "sky_color", kSkyColor);
    set(a, "ground_color", kGroundColor);
    glProgramUniform1i(a, glGetUniformLocation(a, "base_texture"), 0);
  }
  set_camera(s.camera);
  if (GLenum error = glGetError(); error != GL_NO_ERROR)
    fail("OpenGL: setting up the renderer failed (error 0x{:x})", error);
}

AvatarRenderer::~AvatarRenderer() {
  State& s = *state_;
  for (const State::Part& part : s.parts) {
    glDeleteVertexArrays(1, &part.vao);
    const GLuint buffers[] = {part.dynamic, part.uvs, part.indices};
    glDeleteBuffers(3, buffers);
  }
  for (GLuint texture : s.textures)
    if (texture) glDeleteTextures(1, &texture);
  if (s.background_texture) glDeleteTextures(1, &s.background_texture);
  const GLuint vaos[] = {s.floor_vao, s.empty_vao};
  glDeleteVertexArrays(2, vaos);
  glDeleteBuffers(1, &s.floor_buffer);
  for (GLuint program : {s.avatar_program, s.masked_program, s.depth_program, s.floor_program,
                         s.background_program, s.fxaa_program})
    if (program) glDeleteProgram(program);
}

std::size_t AvatarRenderer::frame_bytes() const {
  return static_cast<std::size_t>(state_->options.width) * state_->options.height * 4;
}
const Camera& AvatarRenderer::camera() const { return state_->camera; }

void AvatarRenderer::set_camera(const Camera& camera) {
  State& s = *state_;
  s.camera = camera;
  for (GLuint a : {s.avatar_program, s.masked_program})
    glProgramUniform3fv(a, glGetUniformLocation(a, "camera_position"), 1, camera.position.data());
  const Eigen::Matrix4f view_projection = camera.view_projection();
  for (GLuint program : {s.avatar_program, s.masked_program, s.depth_program, s.floor_program})
    glProgramUniformMatrix4fv(program, glGetUniformLocation(program, "view_projection"), 1,
                              GL_FALSE, view_projection.data());
}
const RenderOptions& AvatarRenderer::options() const { return state_->options; }

void AvatarRenderer::render(const avatar::AvatarFrame& frame,
                            const std::vector<avatar::PosedMesh>& posed,
                            std::span<std::uint8_t> rgba) {
  State& s = *state_;
  if (posed.size() != s.avatar.meshes.size())
    fail("render: {} posed meshes for an avatar of {}", posed.size(), s.avatar.meshes.size());
  s.target.bind();
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  // A plain colour is a clear, which costs nothing on llvmpipe; a full-screen pass costs as much
  // as drawing the avatar (docs/render.md).
  const Vec3& background = s.options.background;
  glClearColor(background.x(), background.y(), background.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (s.background_texture) {
    glUseProgram(s.background_program);
    glBindTextureUnit(0, s.background_texture);
    glBindVertexArray(s.empty_vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }

  if (s.options.floor) {
    std::array<float, 4 * 8> occluders{};
    int count = 0;
    for (int node : s.occluder_nodes) {
      if (count == 8 || static_cast<std::size_t>(node) >= frame.world.size()) break;
      const Vec3 p = frame.world[static_cast<std::size_t>(node)].translation();
      const float radius = count == 0 ? 0.22f : 0.06f;  // the hips' shadow is the body's
      occluders[static_cast<std::size_t>(count) * 4 + 0] = p.x();
      occluders[static_cast<std::size_t>(count) * 4 + 1] = count == 0 ? s.camera.floor_height + 0.25f : p.y();
      occluders[static_cast<std::size_t>(count) * 4 + 2] = p.z();
      occluders[static_cast<std::size_t>(count) * 4 + 3] = radius;
      ++count;
    }
    glProgramUniform4fv(s.floor_program, glGetUniformLocation(s.floor_program, "occluders"), count, occluders.data());
    glProgramUniform1i(s.floor_program, glGetUniformLocation(s.floor_program, "occluder_count"), count);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glUseProgram(s.floor_program);
    glBindVertexArray(s.floor_vao);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glDisable(GL_BLEND);
  }

  // Upload the posed vertices.
  for (const State::Part& part : s.parts) {
    const avatar::Primitive& primitive = s.avatar.meshes[static_cast<std::size_t>(part.mesh)].primitives[static_cast<std::size_t>(part.primitive)];
    const auto& posed_primitives = posed[static_cast<std::size_t>(part.mesh)].primitives;
    if (static_cast<std::size_t>(part.primitive) >= posed_primitives.size())
      fail("render: posed mesh {} has {} primitives, the avatar's {}", part.mesh,
           posed_primitives.size(), s.avatar.meshes[static_cast<std::size_t>(part.mesh)].primitives.size());
    const avatar::PosedPrimitive& pose = posed_primitives[static_cast<std::size_t>(part.primitive)];
    if (pose.positions.size() != primitive.vertex_count())
      fail("render: posed mesh {} has {} vertices, the avatar's {}", part.mesh, pose.positions.size(), primitive.vertex_count());
    const std::vector<Vec3>* normals = &pose.normals;
    if (normals->size() != pose.positions.size()) {
      smooth_normals(pose.positions, primitive.indices, s.normals);
      normals = &s.normals;
    }
    s.upload.resize(pose.positions.size() * 6);
    for (std::size_t v = 0; v < pose.positions.size(); ++v) {
      std::copy_n(pose.positions[v].data(), 3, &s.upload[v * 6]);
      std::copy_n((*normals)[v].data(), 3, &s.upload[v * 6 + 3]);
    }
    glNamedBufferSubData(part.dynamic, 0, static_cast<GLsizeiptr>(s.upload.size() * sizeof(float)), s.upload.data());
  }

  auto material_of = [&](const State::Part& part) {
    const avatar::Primitive& primitive = s.avatar.meshes[static_cast<std::size_t>(part.mesh)].primitives[static_cast<std::size_t>(part.primitive)];
    return primitive.material >= 0 ? s.avatar.materials[static_cast<std::size_t>(primitive.material)] : avatar::Material{};
  };
  auto cull = [](const avatar::Material& material) {
    if (material.double_sided) glDisable(GL_CULL_FACE);
    else glEnable(GL_CULL_FACE);
  };
  // Depth of the opaque parts first: the shading pass then shades each visible pixel once
  // instead of every layer (skin under clothes, hair over the head).
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glUseProgram(s.depth_program);
  for (const State::Part& part : s.parts) {
    const avatar::Material material = material_of(part);
    if (material.alpha_mode != avatar::AlphaMode::opaque) continue;
    cull(material);
    glBindVertexArray(part.vao);
    glDrawElements(GL_TRIANGLES, part.index_count, GL_UNSIGNED_INT, nullptr);
  }
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);

  for (const State::Part& part : s.parts) {
    const avatar::Material material = material_of(part);
    const bool opaque = material.alpha_mode == avatar::AlphaMode::opaque;
    const bool blend = material.alpha_mode == avatar::AlphaMode::blend;
    const GLuint program = material.alpha_mode == avatar::AlphaMode::mask ? s.masked_program : s.avatar_program;
    glUseProgram(program);
    const int t = material.base_color_texture;
    const GLuint texture = t >= 0 && static_cast<std::size_t>(t) < s.textures.size() ? s.textures[static_cast<std::size_t>(t)] : 0;
    glUniform1i(glGetUniformLocation(program, "has_texture"), texture ? 1 : 0);
    if (texture) glBindTextureUnit(0, texture);
    glUniform4fv(glGetUniformLocation(program, "base_factor"), 1, material.base_color_factor.data());
    glUniform1f(glGetUniformLocation(program, "alpha_cutoff"), material.alpha_cutoff);
    glUniform1f(glGetUniformLocation(program, "roughness"), material.roughness_factor);
    cull(material);
    // Opaque parts match the pre-pass's depth exactly (same vertices, same shader maths).
    glDepthFunc(opaque ? GL_LEQUAL : GL_LESS);
    glDepthMask(opaque ? GL_FALSE : GL_TRUE);
    if (blend) {
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
    }
    glBindVertexArray(part.vao);
    glDrawElements(GL_TRIANGLES, part.index_count, GL_UNSIGNED_INT, nullptr);
    if (blend) glDisable(GL_BLEND);
  }
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  s.target.read_rgba(rgba);
  if (s.smoothed) smooth_edges(s, posed, rgba);
  glBindVertexArray(0);
  if (GLenum error = glGetError(); error != GL_NO_ERROR)
    fail("OpenGL: drawing the frame failed (error 0x{:x})", error);
}

}  // namespace orate::render
