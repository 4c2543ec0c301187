#include "orate/pipeline/animate.hpp"

#include <algorithm>
#include <cmath>

#include "orate/core/error.hpp"
#include "orate/face/arkit.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/motion/clip.hpp"

namespace orate::pipeline {

namespace {

// A gap between phrases at least this long is a pause for the face (thinking, gaze).
constexpr double kPauseSeconds = 0.25;

}  // namespace

face::FaceCues face_cues(const Analysis& analysis) {
  face::FaceCues cues;
  const auto& sentences = analysis.text_analysis.sentences;
  for (std::size_t i = 0; i < analysis.phrases.size(); ++i) {
    const auto& p = analysis.phrases[i];
    if (p.end <= p.start) continue;  // no spoken word
    const bool last_of_sentence =
        i + 1 == analysis.phrases.size() || analysis.phrases[i + 1].sentence != p.sentence;
    const bool question =
        last_of_sentence && p.sentence < sentences.size() && sentences[p.sentence].question;
    if (!cues.phrases.empty() && p.start - cues.phrases.back().end >= kPauseSeconds)
      cues.pauses.push_back({cues.phrases.back().end, p.start});
    cues.phrases.push_back({p.start, p.end, p.sentence, question});
  }
  for (const auto& i : analysis.intentions)
    if (i.timed && i.end > i.start)
      cues.intentions.push_back({std::string(text::to_string(i.intention.tag)),
                                 i.intention.intensity, i.start, i.end, i.intention.forced, false});
  for (const auto& tag : analysis.semantic) {
    if (!tag.timed) continue;
    if (tag.tag.kind == text::SemanticKind::emphasis) cues.emphasis.push_back(tag.stroke);
    if (tag.tag.kind == text::SemanticKind::yes) cues.yes.push_back(tag.stroke);
  }
  return cues;
}

FacePerformance animate_face(const Analysis& analysis, const face::FaceTrack& lips,
                             const BodyPerformance* body, const FaceOptions& options) {
  const auto cues = face_cues(analysis);
  const auto& library = options.library ? *options.library : face::default_expression_library();
  FacePerformance out;
  face::FaceLayers layers;
  // One seed for all three layers: each draws its own stream from it (face_random.hpp).
  const face::ProsodyUpperFace prosody(options.upper);
  const face::UpperFaceModel& upper = options.upper_model ? *options.upper_model : prosody;
  layers.upper = upper.animate(
      {analysis.speech, analysis.features, cues, lips, options.seed});
  auto expression_options = options.expressions;
  expression_options.seed = options.seed;
  out.expressions = face::place_expressions(library, cues, expression_options);
  layers.expressions = face::render_expressions(library, out.expressions, lips);
  auto eye_options = options.eyes;
  eye_options.seed = options.seed;
  auto eyes = face::animate_eyes(cues, lips, eye_options);
  out.blinks = std::move(eyes.blinks);
  layers.eyes = std::move(eyes.track);
  if (body) layers.head = head_rotations(body->clip, body_bones(*body), lips);
  out.face = face::fuse_face(lips, analysis.speech, layers, options.fusion);
  return out;
}

std::vector<float> head_rotations(const motion::Clip& clip, const face::FaceTrack& grid) {
  return head_rotations(clip, motion::map_bones(clip.skeleton, "body clip"), grid);
}

std::vector<float> head_rotations(const motion::Clip& clip, const motion::BoneMap& bones,
                                  const face::FaceTrack& grid) {
  using namespace motion;
  const int head = bones.require(Bone::head);
  const int chest = bones.find(Bone::upper_chest).value_or(
      bones.find(Bone::chest).value_or(bones.require(Bone::spine)));
  const auto rest = forward_kinematics(clip.skeleton, clip.skeleton.rest_pose());
  const Quat heading = heading_frame(rest, bones, Vec3::UnitY()).rotation;
  const Quat rest_chest = rest[chest].rotation, rest_head = rest[head].rotation;
  std::vector<float> out;
  out.reserve(static_cast<std::size_t>(grid.frame_count) * 3);
  std::vector<Transform> world;
  for (int f = 0; f < grid.frame_count; ++f) {
    forward_kinematics(clip.skeleton, sample(clip, grid.frame_time(f)), world);
    // The head's turn relative to the chest since the rest pose, on the rest pose's axes, then
    // on the heading frame's (+X the character's left, +Y up, +Z forward).
    const Quat delta = rest_chest * world[chest].rotation.conjugate() * world[head].rotation *
                       rest_head.conjugate();
    const Quat local = heading.conjugate() * delta * heading;
    const Vec3 angles = euler_degrees_from_quat(local, {Axis::y, Axis::x, Axis::z});
    constexpr double kRadians = 3.14159265358979323846 / 180.0;
    // About +Y turns the face towards +X (the character's left); about +X nods down; about +Z
    // tilts the top of the head towards -X (the right shoulder).
    out.push_back(static_cast<float>(-angles.x() * kRadians));
    out.push_back(static_cast<float>(angles.y() * kRadians));
    out.push_back(static_cast<float>(angles.z() * kRadians));
  }
  return out;
}

Performance animate(const AnimateRequest& request) {
  Performance performance;
  performance.analysis = analyze(request.analyze);
  const auto& analysis = performance.analysis;
  performance.face = animate_lips(analysis, request);
  if (request.motion_database)
    performance.body = animate_body(analysis, *request.motion_database, request.body);
  performance.lips = std::move(performance.face);
  auto face = animate_face(analysis, performance.lips,
                           performance.body ? &*performance.body : nullptr, request.face);
  performance.face = std::move(face.face);
  performance.expressions = std::move(face.expressions);
  performance.blinks = std::move(face.blinks);
  return performance;
}

nlohmann::ordered_json to_json(const Performance& performance, const JsonOptions& options) {
  auto out = to_json(performance.analysis, options);
  const auto& track = performance.face;
  nlohmann::ordered_json face;
  face["fps"] = track.fps;
  face["start_time"] = track.start_time;
  face["frame_count"] = track.frame_count;
  auto& channels = face["channels"] = nlohmann::ordered_json::array();
  for (int k = 0; k < face::kBlendShapeCount; ++k)
    channels.push_back(std::string(face::name(static_cast<face::BlendShape>(k))));
  auto& frames = face["frames"] = nlohmann::ordered_json::array();
  for (int i = 0; i < track.frame_count; ++i) {
    auto frame = nlohmann::ordered_json::array();
    for (int k = 0; k < face::kBlendShapeCount; ++k)
      frame.push_back(std::round(track.at(i, static_cast<face::BlendShape>(k)) * 1e4) / 1e4);
    frames.push_back(std::move(frame));
  }
  if (track.has_rotations()) {
    auto& names = face["rotation_channels"] = nlohmann::ordered_json::array();
    for (auto r : face::all_rotations()) names.push_back(face::livelink_name(r));
    auto& rotations = face["rotations"] = nlohmann::ordered_json::array();
    for (int i = 0; i < track.frame_count; ++i) {
      auto frame = nlohmann::ordered_json::array();
      for (auto r : face::all_rotations()) frame.push_back(std::round(track.at(i, r) * 1e4) / 1e4);
      rotations.push_back(std::move(frame));
    }
  }
  auto& expressions = face["expressions"] = nlohmann::ordered_json::array();
  for (const auto& e : performance.expressions) {
    nlohmann::ordered_json item;
    item["name"] = e.name;
    item["group"] = e.group;
    item["intensity"] = std::round(e.intensity * 1e3) / 1e3;
    item["start"] = e.start;
    item["apex"] = e.apex;
    item["release"] = e.release;
    item["end"] = e.end;
    item["forced"] = e.forced;
    item["conversational"] = e.conversational;
    expressions.push_back(std::move(item));
  }
  auto& blinks = face["blinks"] = nlohmann::ordered_json::array();
  for (const auto& b : performance.blinks) {
    constexpr const char* kCauses[] = {"spontaneous", "phrase_boundary", "gaze_shift",
                                       "double_blink"};
    blinks.push_back({{"start", b.start},
                      {"duration", b.duration},
                      {"cause", kCauses[static_cast<int>(b.cause)]}});
  }
  out["face"] = std::move(face);
  if (performance.body) {
    const auto& clip = performance.body->clip;
    nlohmann::ordered_json body;
    body["fps"] = clip.frame_rate;
    body["frame_count"] = clip.frame_count();
    body["joint_count"] = clip.skeleton.size();
    body["plan"] = plan_json(*performance.body, performance.analysis);
    out["body"] = std::move(body);
  }
  return out;
}

}  // namespace orate::pipeline
