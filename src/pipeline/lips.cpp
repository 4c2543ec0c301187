#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/pipeline/animate.hpp"

namespace orate::pipeline {

namespace detail {
std::string embedded_lip_model();  // embedded_lip_model.cpp, generated from assets/
}  // namespace detail

namespace {

// The track resampled (linearly) onto the features' frames, so every later stage shares one grid.
face::FaceTrack on_grid(const face::FaceTrack& track, const audio::Features& grid) {
  auto out = face::FaceTrack::neutral(grid.fps, grid.frame_count, false, grid.start_time);
  for (int i = 0; i < out.frame_count; ++i)
    for (auto shape : face::all_blend_shapes())
      out.set(i, shape, track.sample(shape, out.frame_time(i)));
  return out;
}

}  // namespace

const face::LipModel* default_lip_model() {
  static std::once_flag once;
  static std::optional<face::LipModel> model;
  std::call_once(once, [] {
    const char* env = std::getenv("ORATE_LIP_MODEL");
    if (env && *env) {
      if (!std::filesystem::exists(env)) fail("ORATE_LIP_MODEL: {} does not exist", env);
      model.emplace(face::LipModel::load(env));
      log::info("lips: learned model {}", env);
    } else {
      model.emplace(face::parse_lip_model(detail::embedded_lip_model(), "the built-in lip model"));
    }
  });
  return model ? &*model : nullptr;
}

face::FaceTrack animate_lips(const Analysis& analysis, const AnimateRequest& request) {
  bool has_phonemes = false;
  for (const auto& p : analysis.speech.phonemes) has_phonemes |= p.value.word >= 0;
  const face::LipModel* learned = nullptr;
  if (request.lip_model != LipModelChoice::coarticulation) {
    learned = request.learned_lips ? request.learned_lips : default_lip_model();
    if (!learned && request.lip_model == LipModelChoice::learned)
      fail("lip model 'learned': no weights (train them with `orate train face`)");
    if (analysis.speech.audio.samples.empty()) learned = nullptr;
  }
  face::FaceTrack lips;
  if (learned)
    lips = on_grid(learned->animate(analysis.speech, {}), analysis.features);
  else if (has_phonemes)
    lips = face::coarticulate(analysis.speech, analysis.features, request.lips);
  else
    lips = face::coarticulate_audio(analysis.features, request.audio_lips);
  return has_phonemes ? face::correct_articulation(lips, analysis.speech, request.correction)
                      : lips;
}

}  // namespace orate::pipeline
