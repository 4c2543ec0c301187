#include "orate/pipeline/animate.hpp"

#include <cmath>

#include "orate/face/arkit.hpp"

namespace orate::pipeline {

Performance animate(const AnimateRequest& request) {
  Performance performance;
  performance.analysis = analyze(request.analyze);
  const auto& analysis = performance.analysis;
  bool has_phonemes = false;
  for (const auto& p : analysis.speech.phonemes) has_phonemes |= p.value.word >= 0;
  face::FaceTrack lips = has_phonemes
                             ? face::coarticulate(analysis.speech, analysis.features, request.lips)
                             : face::coarticulate_audio(analysis.features, request.audio_lips);
  performance.face = has_phonemes
                         ? face::correct_articulation(lips, analysis.speech, request.correction)
                         : std::move(lips);
  if (request.motion_database)
    performance.body = animate_body(analysis, *request.motion_database, request.body);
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
