// The motion database file. Little-endian; after the 16-byte header, tagged sections in a fixed
// order, each `tag[4] u32 byte_length payload`. The full layout is in docs/motion-db.md.
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string_view>

#include "orate/body/motion_database.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"

namespace orate::body {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the motion database file is little-endian; add byte swapping for this host");

constexpr std::uint32_t kEndianCheck = 0x01020304u;
constexpr std::size_t kMaxDatabaseBytes = std::size_t{4} << 30;

class Writer {
 public:
  template <typename T>
  void put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* bytes = reinterpret_cast<const char*>(&value);
    buffer_.append(bytes, sizeof(T));
  }
  void u8(int v) { put(static_cast<std::uint8_t>(v)); }
  void i32(int v) { put(static_cast<std::int32_t>(v)); }
  void u32(std::size_t v) { put(static_cast<std::uint32_t>(v)); }
  void f32(double v) { put(static_cast<float>(v)); }
  void f64(double v) { put(v); }
  void raw(std::string_view bytes) { buffer_.append(bytes); }
  void str(std::string_view s) {
    u32(s.size());
    buffer_.append(s);
  }
  void vec3(const motion::Vec3& v) {
    f32(v.x());
    f32(v.y());
    f32(v.z());
  }
  void floats(std::span<const float> values) {
    buffer_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  }
  // Sections: begin writes the tag and a placeholder length that end fills in.
  void begin(const char (&tag)[5]) {
    buffer_.append(tag, 4);
    length_at_ = buffer_.size();
    u32(0);
  }
  void end() {
    const auto length = static_cast<std::uint32_t>(buffer_.size() - length_at_ - 4);
    std::memcpy(buffer_.data() + length_at_, &length, sizeof(length));
  }
  const std::string& bytes() const { return buffer_; }

 private:
  std::string buffer_;
  std::size_t length_at_ = 0;
};

class Reader {
 public:
  Reader(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}

  template <typename T>
  T get() {
    need(sizeof(T));
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  int u8() { return get<std::uint8_t>(); }
  int i32() { return get<std::int32_t>(); }
  std::size_t u32() { return get<std::uint32_t>(); }
  double f32() {
    const float v = get<float>();
    if (!std::isfinite(v)) fail("{}: section {}: value at byte {} is not finite", source_, section_, at_ - 4);
    return v;
  }
  double f64() { return get<double>(); }
  int count(std::string_view what, std::size_t bytes_each) {
    const std::size_t n = u32();
    if (bytes_each > 0 && n > (bytes_.size() - at_) / bytes_each)
      fail("{}: truncated: section {} declares {} {}, more than the file holds", source_, section_,
           n, what);
    return static_cast<int>(n);
  }
  std::string str() {
    const std::size_t n = u32();
    need(n);
    std::string s(bytes_.substr(at_, n));
    at_ += n;
    return s;
  }
  motion::Vec3 vec3() {
    const double x = f32(), y = f32(), z = f32();
    return {x, y, z};
  }
  void floats(std::vector<float>& out, std::size_t n) {
    need(n * sizeof(float));
    out.resize(n);
    std::memcpy(out.data(), bytes_.data() + at_, n * sizeof(float));
    at_ += n * sizeof(float);
    for (float v : out)
      if (!std::isfinite(v)) fail("{}: section {} holds a value that is not finite", source_, section_);
  }
  void begin(const char (&tag)[5]) {
    section_ = "header";
    need(8);
    const std::string_view found = bytes_.substr(at_, 4);
    if (found != std::string_view(tag, 4))
      fail("{}: expected section '{}' at byte {}, found '{}' (damaged file?)", source_, tag, at_,
           printable(found));
    section_ = tag;
    at_ += 4;
    const std::size_t length = u32();
    need(length);
    start_ = at_;
    end_ = at_ + length;
  }
  void end() {
    if (at_ != end_)
      fail("{}: section {} declares {} bytes, its contents take {} (damaged file?)", source_,
           section_, end_ - start_, at_ - start_);
  }
  void finish() {
    if (at_ != bytes_.size())
      fail("{}: {} unexpected bytes after the last section", source_, bytes_.size() - at_);
  }
  const std::string& source() const { return source_; }
  const std::string& section() const { return section_; }

 private:
  static std::string printable(std::string_view s) {
    std::string out;
    for (char c : s) out += (c >= 32 && c < 127) ? c : '?';
    return out;
  }
  void need(std::size_t n) {
    if (n > bytes_.size() - at_)
      fail("{}: truncated: section {} needs {} more bytes at byte {}, the file ends at {}", source_,
           section_, n, at_, bytes_.size());
  }
  std::string_view bytes_;
  std::string source_;
  std::string section_ = "header";
  std::size_t at_ = 0;
  std::size_t start_ = 0;
  std::size_t end_ = 0;
};

std::vector<int> translated_joints(const motion::Skeleton& skeleton) {
  std::vector<int> out;
  for (int j = 0; j < skeleton.size(); ++j)
    for (motion::Channel c : skeleton.joint(j).channels)
      if (!motion::is_rotation(c)) {
        out.push_back(j);
        break;
      }
  return out;
}

// Kind ids in the file index this table, so reordering the enum does not change the format.
std::vector<text::SemanticKind> kind_table() {
  std::vector<text::SemanticKind> kinds;
  for (std::size_t k = 0; k < text::kSemanticKindCount; ++k)
    kinds.push_back(static_cast<text::SemanticKind>(k));
  return kinds;
}

}  // namespace

void save_motion_database(const std::filesystem::path& path, const MotionDatabase& db) {
  db.validate(path.string());
  Writer w;
  w.raw(std::string_view(kMotionDatabaseMagic, sizeof(kMotionDatabaseMagic)));
  w.put(kMotionDatabaseVersion);
  w.put(kEndianCheck);

  w.begin("HEAD");
  w.f64(db.frame_rate);
  w.f64(db.leg_length);
  w.vec3(db.up);
  w.end();

  w.begin("SKEL");
  w.u32(static_cast<std::size_t>(db.skeleton.size()));
  for (const motion::Joint& joint : db.skeleton.joints()) {
    w.str(joint.name);
    w.i32(joint.parent);
    w.vec3(joint.offset);
    w.u8(static_cast<int>(joint.channels.size()));
    for (motion::Channel c : joint.channels) w.u8(static_cast<int>(c));
    w.u8(joint.end_site ? 1 : 0);
    if (joint.end_site) w.vec3(*joint.end_site);
  }
  w.end();

  w.begin("BONE");  // the rig table's name ("" when none), then bone name -> joint index
  w.str(db.bones.rig ? motion::rig_name(*db.bones.rig) : std::string_view());
  w.u32(static_cast<std::size_t>(db.bones.mapped_count()));
  for (motion::Bone bone : motion::all_bones())
    if (auto joint = db.bones.find(bone)) {
      w.str(motion::bone_name(bone));
      w.i32(*joint);
    }
  w.end();

  w.begin("KIND");
  const auto kinds = kind_table();
  w.u32(kinds.size());
  for (text::SemanticKind k : kinds) w.str(text::to_string(k));
  w.end();

  w.begin("TAKE");
  w.u32(db.takes.size());
  for (const MotionTake& take : db.takes) {
    w.str(take.source);
    w.u32(take.style.size());
    for (const std::string& tag : take.style) w.str(tag);
    w.f64(take.source_frame_rate);
    w.u32(static_cast<std::size_t>(take.frame_count));
  }
  w.end();

  w.begin("FRAM");  // per frame: every joint's rotation (x y z w), then translated joints' xyz
  const std::vector<int> moved = translated_joints(db.skeleton);
  w.u32(db.frames.size());
  w.u32(moved.size());
  for (int j : moved) w.i32(j);
  for (const motion::Pose& pose : db.frames) {
    for (const motion::Quat& q : pose.rotations) {
      w.f32(q.x());
      w.f32(q.y());
      w.f32(q.z());
      w.f32(q.w());
    }
    for (int j : moved) w.vec3(pose.translations[static_cast<std::size_t>(j)]);
  }
  w.floats(db.strength);
  w.end();

  w.begin("NODE");
  w.u32(db.nodes.size());
  for (const MotionNode& node : db.nodes) {
    w.i32(node.take);
    w.i32(node.first_frame);
    w.i32(node.end_frame);
    w.i32(node.kind ? static_cast<int>(*node.kind) : -1);
    w.i32(node.stroke_frame);
    w.f32(node.mean_strength);
    w.f32(node.peak_strength);
  }
  w.end();

  w.begin("FEAT");
  w.u32(db.features.bones.size());
  for (motion::Bone bone : db.features.bones) w.str(motion::bone_name(bone));
  w.i32(db.features.window);
  w.f32(db.features.position_scale);
  w.f32(db.features.velocity_scale);
  w.floats(db.start_features);
  w.floats(db.end_features);
  w.end();

  w.begin("EDGE");
  w.u32(db.edges.size());
  for (const MotionEdge& edge : db.edges) {
    w.i32(edge.from);
    w.i32(edge.to);
    w.f32(edge.cost);
  }
  w.end();

  w.begin("REPT");
  const BuildReport& r = db.report;
  w.f64(r.sigma);
  w.f64(r.sigma_percentile);
  w.put(static_cast<std::int64_t>(r.costs_compared));
  w.i32(r.edges_above_sigma);
  w.i32(r.nodes_before_pruning);
  w.i32(r.nodes_dropped);
  w.f64(r.seconds_dropped);
  w.f64(r.min_node_seconds);
  w.f64(r.max_node_seconds);
  w.end();

  AtomicOutput out(path);
  {
    std::ofstream file(out.temp_path(), std::ios::binary);
    file.write(w.bytes().data(), static_cast<std::streamsize>(w.bytes().size()));
    file.close();
    if (!file) fail("{}: cannot write the motion database", path.string());
  }
  out.commit();
}

MotionDatabase load_motion_database(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string bytes = read_text_file(path, kMaxDatabaseBytes);
  if (bytes.size() < sizeof(kMotionDatabaseMagic) ||
      std::memcmp(bytes.data(), kMotionDatabaseMagic, sizeof(kMotionDatabaseMagic)) != 0)
    fail("{}: not an orate motion database (no ORATEMDB tag at the start)", source);
  Reader r(bytes, source);
  r.get<std::array<char, 8>>();
  const std::uint32_t version = r.get<std::uint32_t>();
  if (version != kMotionDatabaseVersion)
    fail("{}: motion database format version {}, this orate reads version {}: rebuild it with "
         "'orate motion-db build'",
         source, version, kMotionDatabaseVersion);
  if (r.get<std::uint32_t>() != kEndianCheck)
    fail("{}: motion database written with another byte order", source);

  MotionDatabase db;
  r.begin("HEAD");
  db.frame_rate = r.f64();
  db.leg_length = r.f64();
  db.up = r.vec3();
  r.end();

  r.begin("SKEL");
  const int joint_count = r.count("joints", 10);
  for (int j = 0; j < joint_count; ++j) {
    motion::Joint joint;
    joint.name = r.str();
    joint.parent = r.i32();
    joint.offset = r.vec3();
    const int channels = r.u8();
    joint.channels.clear();
    for (int c = 0; c < channels; ++c) {
      const int channel = r.u8();
      if (channel > static_cast<int>(motion::Channel::z_rotation))
        fail("{}: joint '{}' has channel id {}, not a channel", source, joint.name, channel);
      joint.channels.push_back(static_cast<motion::Channel>(channel));
    }
    if (r.u8() != 0) joint.end_site = r.vec3();
    try {
      db.skeleton.add_joint(joint);
    } catch (const Error& error) {
      fail("{}: section SKEL: {}", source, error.what());
    }
  }
  r.end();

  r.begin("BONE");
  const std::string rig = r.str();
  for (motion::Rig known : motion::all_rigs())
    if (motion::rig_name(known) == rig) db.bones.rig = known;
  const int bone_count = r.count("bones", 8);
  for (int b = 0; b < bone_count; ++b) {
    const std::string name = r.str();
    const int joint = r.i32();
    const auto bone = motion::parse_bone_name(name);
    if (!bone || joint < 0 || joint >= db.skeleton.size())
      fail("{}: section BONE: bone '{}' -> joint {} is not valid", source, name, joint);
    db.bones.set(*bone, joint);
  }
  r.end();

  r.begin("KIND");
  std::vector<text::SemanticKind> kinds;
  const int kind_count = r.count("kinds", 4);
  for (int k = 0; k < kind_count; ++k) {
    const std::string name = r.str();
    const auto kind = text::semantic_kind_named(name);
    if (!kind) fail("{}: section KIND: '{}' is not a semantic kind", source, name);
    kinds.push_back(*kind);
  }
  r.end();

  r.begin("TAKE");
  const int take_count = r.count("takes", 16);
  int next_frame = 0;
  for (int t = 0; t < take_count; ++t) {
    MotionTake take;
    take.source = r.str();
    const int tags = r.count("style tags", 4);
    for (int s = 0; s < tags; ++s) take.style.push_back(r.str());
    take.source_frame_rate = r.f64();
    take.frame_count = static_cast<int>(r.u32());
    take.first_frame = next_frame;
    next_frame += take.frame_count;
    db.takes.push_back(std::move(take));
  }
  r.end();

  r.begin("FRAM");
  const std::size_t frame_count = r.u32();
  const int moved_count = r.count("translated joints", 4);
  std::vector<int> moved;
  for (int k = 0; k < moved_count; ++k) {
    const int j = r.i32();
    if (j < 0 || j >= db.skeleton.size()) fail("{}: section FRAM: joint {} out of range", source, j);
    moved.push_back(j);
  }
  const motion::Pose rest = db.skeleton.rest_pose();
  const std::size_t floats_per_frame =
      static_cast<std::size_t>(joint_count) * 4 + moved.size() * 3 + 1;
  std::vector<float> block;
  r.floats(block, frame_count * (floats_per_frame - 1));
  db.frames.reserve(frame_count);
  std::size_t at = 0;
  for (std::size_t f = 0; f < frame_count; ++f) {
    motion::Pose pose = rest;
    for (auto& q : pose.rotations) {
      q = motion::Quat(block[at + 3], block[at], block[at + 1], block[at + 2]);
      at += 4;
    }
    for (int j : moved) {
      pose.translations[static_cast<std::size_t>(j)] = {block[at], block[at + 1], block[at + 2]};
      at += 3;
    }
    db.frames.push_back(std::move(pose));
  }
  r.floats(db.strength, frame_count);
  r.end();

  r.begin("NODE");
  const int node_count = r.count("nodes", 28);
  for (int n = 0; n < node_count; ++n) {
    MotionNode node;
    node.take = r.i32();
    node.first_frame = r.i32();
    node.end_frame = r.i32();
    const int kind = r.i32();
    if (kind >= static_cast<int>(kinds.size()) || kind < -1)
      fail("{}: node {} has kind id {}, the KIND table has {}", source, n, kind, kinds.size());
    if (kind >= 0) node.kind = kinds[static_cast<std::size_t>(kind)];
    node.stroke_frame = r.i32();
    node.mean_strength = static_cast<float>(r.f32());
    node.peak_strength = static_cast<float>(r.f32());
    db.nodes.push_back(node);
  }
  r.end();

  r.begin("FEAT");
  const int feature_bones = r.count("feature bones", 4);
  for (int b = 0; b < feature_bones; ++b) {
    const std::string name = r.str();
    const auto bone = motion::parse_bone_name(name);
    if (!bone || !db.bones.has(*bone))
      fail("{}: section FEAT: '{}' is not a mapped bone", source, name);
    db.features.bones.push_back(*bone);
  }
  db.features.window = r.i32();
  if (db.features.window < 1 || db.features.window > 1000)
    fail("{}: section FEAT: window of {} frames", source, db.features.window);
  db.features.position_scale = static_cast<float>(r.f32());
  db.features.velocity_scale = static_cast<float>(r.f32());
  const auto boundary_floats =
      static_cast<std::size_t>(node_count) * static_cast<std::size_t>(db.features.floats_per_boundary());
  r.floats(db.start_features, boundary_floats);
  r.floats(db.end_features, boundary_floats);
  r.end();

  r.begin("EDGE");
  const int edge_count = r.count("edges", 12);
  db.edge_offsets.assign(static_cast<std::size_t>(node_count) + 1, 0);
  for (int e = 0; e < edge_count; ++e) {
    MotionEdge edge;
    edge.from = r.i32();
    edge.to = r.i32();
    edge.cost = static_cast<float>(r.f32());
    if (edge.from < 0 || edge.from >= node_count || edge.to < 0 || edge.to >= node_count ||
        (!db.edges.empty() && edge.from < db.edges.back().from))
      fail("{}: edge {} ({} -> {}) does not fit {} nodes sorted by origin", source, e, edge.from,
           edge.to, node_count);
    db.edge_offsets[static_cast<std::size_t>(edge.from) + 1]++;
    db.edges.push_back(edge);
  }
  for (std::size_t n = 1; n < db.edge_offsets.size(); ++n) db.edge_offsets[n] += db.edge_offsets[n - 1];
  r.end();

  r.begin("REPT");
  BuildReport& rep = db.report;
  rep.sigma = r.f64();
  rep.sigma_percentile = r.f64();
  rep.costs_compared = r.get<std::int64_t>();
  rep.edges_above_sigma = r.i32();
  rep.nodes_before_pruning = r.i32();
  rep.nodes_dropped = r.i32();
  rep.seconds_dropped = r.f64();
  rep.min_node_seconds = r.f64();
  rep.max_node_seconds = r.f64();
  r.end();
  r.finish();

  db.validate(source);
  return db;
}

}  // namespace orate::body
