// The learned lip model on real capture, for docs/benchmarks.md: FACEGOOD's 5 Mandarin pairs by
// 5-fold cross-validation by recording, audio only. Each fold trains on the other 4 takes (and
// their speed-perturbed copies) for a fixed number of steps and evaluates on the held-out 5th; with
// --validate, it trains on 3, early-stops on the 4th and evaluates on the 5th; with --pick-steps,
// that early-stopped run only chooses the step count, and the model tested is then trained on all
// 4 for that many steps, so the step count is chosen without the test take. Baselines: the mean
// pose of the training targets, the loudness-driven jaw alone (the coarticulation model's jaw from
// energy, every other channel at rest) and the loudness-driven audio-only coarticulation model
// (face::coarticulate_audio: jaw from loudness plus spectral lip shapes). Metrics over
// face::active_mouth_channels() (face::compare_face_tracks). Prints Markdown.
//
//   eval_lip_facegood [--data DIR] [--steps N] [--minutes M] [--seed S] [--fold K]
//                     [--validate | --pick-steps]
//                     [--past-frames P]    (the attention band's reach back; default 15)
//                     [--correlation W]    (the training loss's correlation weight; default 0.3)
//                     [--speeds F,F | none] (speed-perturbed training copies; default 0.9,1.1)
//                     [--dropout D] [--noise N] [--window FRAMES] [--learning-rate LR]
//                     [--model-dim D] [--layers L]   (training options and network size)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "orate/audio/features.hpp"
#include "orate/core/log.hpp"
#include "orate/face/coarticulation.hpp"
#include "orate/face/lip_model.hpp"
#include "orate/face/track_comparison.hpp"
#include "orate/train/lip_training.hpp"

using namespace orate;

namespace {

struct Row {
  double mean_r = 0, mse = 0, jaw_r = 0, funnel_r = 0, pucker_r = 0, lag_ms = 0;
};

Row row_of(const face::TrackComparison& c) {
  Row row{c.mean_r, c.mean_mse, 0, 0, 0, 1000.0 * c.lag_seconds};
  for (const auto& ch : c.channels) {
    if (ch.shape == face::BlendShape::jawOpen) row.jaw_r = ch.pearson_r;
    if (ch.shape == face::BlendShape::mouthFunnel) row.funnel_r = ch.pearson_r;
    if (ch.shape == face::BlendShape::mouthPucker) row.pucker_r = ch.pearson_r;
  }
  return row;
}

void print_row(const std::string& fold, const std::string& model, const Row& r) {
  std::printf("| %s | %s | %.3f | %.4f | %.3f | %.3f | %.3f | %.0f |\n", fold.c_str(),
              model.c_str(), r.mean_r, r.mse, r.jaw_r, r.funnel_r, r.pucker_r, r.lag_ms);
}

}  // namespace

int run(int argc, char** argv) {
  std::string data = ORATE_DATA_DIR;
  train::TrainOptions options;
  options.max_steps = 800;
  options.max_minutes = 5;
  int only_fold = -1;
  bool validate = false, pick_steps = false;
  std::vector<double> speeds = {0.9, 1.1};
  auto config = train::default_lip_config();
  // The options that set one number.
  const std::map<std::string, int*> whole = {
      {"--steps", &options.max_steps},        {"--fold", &only_fold},
      {"--past-frames", &config.past_frames}, {"--window", &options.window_frames},
      {"--model-dim", &config.model_dim},     {"--layers", &config.layers}};
  const std::map<std::string, double*> real = {
      {"--minutes", &options.max_minutes},      {"--correlation", &options.correlation_weight},
      {"--dropout", &options.dropout},          {"--noise", &options.input_noise},
      {"--learning-rate", &options.learning_rate}};
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--validate" || arg == "--pick-steps") {
      (arg == "--validate" ? validate : pick_steps) = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "eval_lip_facegood: %s needs a value\n", arg.c_str());
      return 2;
    }
    std::string value = argv[++i];
    if (auto w = whole.find(arg); w != whole.end())
      *w->second = std::atoi(value.c_str());
    else if (auto r = real.find(arg); r != real.end())
      *r->second = std::atof(value.c_str());
    else if (arg == "--data")
      data = value;
    else if (arg == "--seed")
      options.seed = std::strtoull(value.c_str(), nullptr, 10);
    else if (arg == "--speeds") {
      speeds.clear();
      for (std::size_t at = 0; value != "none" && at < value.size();) {
        auto comma = value.find(',', at);
        speeds.push_back(std::atof(value.substr(at, comma - at).c_str()));
        at = comma == std::string::npos ? value.size() : comma + 1;
      }
    } else {
      std::fprintf(stderr, "eval_lip_facegood: unknown option %s\n", arg.c_str());
      return 2;
    }
  }
  log::set_level(log::Level::error);
  const std::string dir = data + "/face/facegood";
  auto recordings = train::read_facegood(dir, config, speeds);
  std::vector<std::string> takes;  // the originals, in order
  for (const auto& r : recordings)
    if (r.original()) takes.push_back(r.name);
  const auto channels = face::active_mouth_channels();
  const int n = static_cast<int>(takes.size());
  if (only_fold >= n || n < 3) {
    std::fprintf(stderr, "eval_lip_facegood: %d takes in %s, no fold %d\n", n, dir.c_str(),
                 only_fold);
    return 2;
  }
  if (validate && pick_steps) {
    std::fprintf(stderr, "eval_lip_facegood: --validate or --pick-steps, not both\n");
    return 2;
  }
  std::printf("## FACEGOOD, %d folds by recording (%s), audio only\n\n", n,
              validate     ? "train 3, validate 1, test 1"
              : pick_steps ? "steps picked on 3 + 1, then train 4, test 1"
                           : "train 4, test 1");
  std::string speed_list;
  for (double f : speeds) {
    char factor[32];
    std::snprintf(factor, sizeof factor, "%s%.2fx", speed_list.empty() ? "" : ", ", f);
    speed_list += factor;
  }
  std::printf(
      "Mean over the %zu active mouth channels; %s%d steps or %.0f min per fold, seed %llu, "
      "correlation weight %.2f, speed copies: %s.\n\n",
      channels.size(), validate || pick_steps ? "up to " : "", options.max_steps, options.max_minutes,
      static_cast<unsigned long long>(options.seed), options.correlation_weight,
      speed_list.empty() ? "none" : speed_list.c_str());
  std::printf(
      "| held out | model | mean r | MSE | jawOpen r | mouthFunnel r | mouthPucker r | lag ms |\n"
      "|---|---|---|---|---|---|---|---|\n");
  Row sum[4];
  const char* names[4] = {"mean pose", "loudness, jaw only", "loudness (coarticulate_audio)",
                          "learned, audio only"};
  int folds = 0;
  // Per channel, summed over folds: r of the two loudness models and of the learned one.
  std::vector<double> channel_r[3];
  for (auto& c : channel_r) c.assign(channels.size(), 0.0);
  for (int k = 0; k < n; ++k) {
    if (only_fold >= 0 && k != only_fold) continue;
    const auto& held_out = takes[static_cast<std::size_t>(k)];
    const auto& validating = takes[static_cast<std::size_t>((k + 1) % n)];
    std::vector<train::Recording> train_set, validation;
    for (const auto& r : recordings) {
      if (r.source == held_out) continue;
      if ((validate || pick_steps) && r.source == validating) {
        if (r.original()) validation.push_back(r);
        continue;
      }
      train_set.push_back(r);
    }
    train::TrainReport report;
    auto weights = train::train_lip_model(train_set, validation, config, options, &report);
    if (pick_steps) {
      // The early-stopped run chose the step count; train again on all four for that many.
      auto fixed = options;
      fixed.max_steps = report.best_step;
      for (const auto& r : recordings)
        if (r.source == validating) train_set.push_back(r);
      const int picked = report.best_step;
      weights = train::train_lip_model(train_set, {}, config, fixed, &report);
      std::fprintf(stderr, "fold %s: %d steps picked by validation\n", held_out.c_str(), picked);
    }
    const auto take = held_out.substr(std::string("facegood/").size());
    auto truth = train::read_facegood_track(dir, take);
    speech::SpeechTrack speech;
    speech.audio = audio::load_audio(dir + "/wav/" + take + ".wav");
    auto learned = face::LipModel(weights).animate(speech, {});
    auto features = audio::extract_features(speech.audio, {});
    auto loudness = face::coarticulate_audio(features, {});
    // The baseline as written: the jaw channel from loudness alone, the rest at rest.
    auto jaw_only = face::FaceTrack::neutral(loudness.fps, loudness.frame_count);
    for (int i = 0; i < loudness.frame_count; ++i)
      jaw_only.set(i, face::BlendShape::jawOpen, loudness.at(i, face::BlendShape::jawOpen));
    // Mean pose: every training target frame's mean (real speed only), held constant.
    auto mean_pose = face::FaceTrack::neutral(truth.fps, truth.frame_count);
    std::vector<double> mean(config.outputs.size());
    double frames = 0;
    for (const auto& r : train_set) {
      if (!r.original()) continue;
      for (int i = 0; i < r.inputs.frame_count; ++i, ++frames)
        for (std::size_t c = 0; c < mean.size(); ++c)
          mean[c] += r.targets[static_cast<std::size_t>(i) * mean.size() + c];
    }
    for (int i = 0; i < mean_pose.frame_count; ++i)
      for (std::size_t c = 0; c < mean.size(); ++c)
        mean_pose.set(i, config.outputs[c], static_cast<float>(mean[c] / frames));
    face::TrackComparison compared[4] = {face::compare_face_tracks(mean_pose, truth, channels),
                                         face::compare_face_tracks(jaw_only, truth, channels),
                                         face::compare_face_tracks(loudness, truth, channels),
                                         face::compare_face_tracks(learned, truth, channels)};
    for (std::size_t c = 0; c < channels.size(); ++c)
      for (int m = 0; m < 3; ++m) channel_r[m][c] += compared[m + 1].channels[c].pearson_r;
    for (int m = 0; m < 4; ++m) {
      Row row = row_of(compared[m]);
      print_row(take, names[m], row);
      sum[m].mean_r += row.mean_r;
      sum[m].mse += row.mse;
      sum[m].jaw_r += row.jaw_r;
      sum[m].funnel_r += row.funnel_r;
      sum[m].pucker_r += row.pucker_r;
      sum[m].lag_ms += row.lag_ms;
    }
    std::fprintf(stderr, "fold %s: %d steps (best %d), %.0f s\n", take.c_str(), report.steps,
                 report.best_step, report.seconds);
    ++folds;
    std::fflush(stdout);
  }
  for (int m = 0; m < 4; ++m) {
    Row r = sum[m];
    for (double* v : {&r.mean_r, &r.mse, &r.jaw_r, &r.funnel_r, &r.pucker_r, &r.lag_ms})
      *v /= folds;
    print_row("**mean of folds**", names[m], r);
  }
  std::printf(
      "\nPearson r per channel, mean of folds:\n\n| channel | jaw only | coarticulate_audio | "
      "learned |\n|---|---|---|---|\n");
  for (std::size_t c = 0; c < channels.size(); ++c)
    std::printf("| %s | %.3f | %.3f | %.3f |\n", std::string(face::name(channels[c])).c_str(),
                channel_r[0][c] / folds, channel_r[1][c] / folds, channel_r[2][c] / folds);
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_lip_facegood: %s\n", e.what());
    return 1;
  }
}
