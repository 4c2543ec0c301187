// The upper-face training corpus: synthetic speech with the prosody model's targets.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "orate/core/error.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/train/upper_face_training.hpp"

namespace orate::train {

face::UpperFaceModelConfig default_upper_face_config() {
  face::UpperFaceModelConfig config;
  const auto channels = face::upper_face_channels();
  config.outputs.assign(channels.begin(), channels.end());
  return config;
}

std::vector<UpperFaceRecording> upper_face_corpus(const face::UpperFaceModelConfig& config,
                                                  const UpperFaceCorpusOptions& options) {
  if (options.seeds.empty()) fail("upper-face corpus: give at least one prosody-model seed");
  const face::ProsodyUpperFace prosody(options.prosody);
  std::vector<UpperFaceRecording> out;
  for (const auto& u : synthetic_utterances(options.synthetic)) {
    pipeline::AnalyzeRequest request;
    request.text = u.text;
    request.language = "en-us";
    request.tts = u.tts;
    request.features = face::upper_face_feature_options(config);
    const auto analysis = pipeline::analyze(request);
    const auto cues = pipeline::face_cues(analysis);
    const auto& features = analysis.features;
    const auto inputs = face::make_upper_face_inputs(features);
    const auto grid =
        face::FaceTrack::neutral(config.fps, features.frame_count, false, features.start_time);
    for (auto seed : options.seeds) {
      auto target = prosody.animate({analysis.speech, features, cues, grid, seed});
      UpperFaceRecording r;
      r.name = fmt::format("upper/{}/seed{}", u.name, seed);
      r.group = fmt::format("{:03d}", u.group);
      r.inputs = inputs;
      for (int i = 0; i < target.frame_count; ++i)
        for (auto shape : config.outputs) r.targets.push_back(target.at(i, shape));
      out.push_back(std::move(r));
    }
  }
  return out;
}

std::vector<UpperFaceRecording> read_upper_face_livelink(const std::filesystem::path& dir,
                                                         const face::UpperFaceModelConfig& config) {
  std::vector<UpperFaceRecording> out;
  for (const auto& csv : livelink_captures(dir)) {
    const auto wav = std::filesystem::path(csv).replace_extension(".wav");
    const auto track = read_livelink_capture(csv);
    const auto audio = audio::load_audio(wav);
    if (audio.samples.empty()) fail("{}: the audio is empty", wav.string());
    const auto features = audio::extract_features(audio, face::upper_face_feature_options(config));
    UpperFaceRecording r;
    r.name = "livelink/" + csv.stem().string();
    r.group = r.name;
    r.inputs = face::make_upper_face_inputs(features);
    // The capture sampled at the feature frames; frames past either end are dropped.
    const int frames = std::min(features.frame_count,
                                static_cast<int>(std::floor(track.duration() * config.fps + 1e-6)));
    if (frames < 2)
      fail("{}: the capture and its audio overlap by less than two frames", csv.string());
    r.inputs.frame_count = frames;
    r.inputs.audio.resize(static_cast<std::size_t>(frames) * config.audio_dim());
    for (int i = 0; i < frames; ++i)
      for (auto shape : config.outputs) r.targets.push_back(track.sample(shape, i / config.fps));
    out.push_back(std::move(r));
  }
  return out;
}

UpperFaceSplit split_upper_face_corpus(std::vector<UpperFaceRecording> recordings,
                                       const std::vector<std::string>& validation_groups,
                                       double fraction, std::uint64_t seed) {
  if (!(fraction >= 0.0 && fraction < 1.0)) fail("validation fraction {} out of [0, 1)", fraction);
  std::vector<std::string> groups;
  for (const auto& r : recordings)
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
  std::vector<std::string> chosen = validation_groups;
  for (const auto& g : chosen)
    if (std::find(groups.begin(), groups.end(), g) == groups.end())
      fail("validation group '{}' is not among the training data", g);
  if (chosen.empty()) {
    std::mt19937_64 rng(seed);
    std::shuffle(groups.begin(), groups.end(), rng);
    auto n = static_cast<std::size_t>(std::round(fraction * static_cast<double>(groups.size())));
    if (fraction > 0.0 && groups.size() >= 2) n = std::max<std::size_t>(n, 1);
    chosen.assign(groups.begin(), groups.begin() + static_cast<long>(n));
  }
  UpperFaceSplit split;
  for (auto& r : recordings)
    (std::find(chosen.begin(), chosen.end(), r.group) != chosen.end() ? split.validation
                                                                      : split.train)
        .push_back(std::move(r));
  return split;
}

}  // namespace orate::train
