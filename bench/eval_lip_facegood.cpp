// The learned lip model on real capture, for docs/benchmarks.md: FACEGOOD's 5 Mandarin pairs by
// 5-fold cross-validation by recording (each fold: train on 3, validate/early-stop on 1, evaluate
// on the held-out 5th, audio only), against the mean pose of the training targets and the loudness-
// driven audio-only coarticulation model (face::coarticulate_audio). Metrics over
// face::active_mouth_channels() (face::compare_face_tracks). Prints Markdown.
//
//   eval_lip_facegood [--data DIR] [--steps N] [--minutes M] [--seed S] [--fold K]
//                     [--past-frames P]   (the attention band's reach back; default 15)
#include <cstdio>
#include <cstdlib>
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

int main(int argc, char** argv) {
  std::string data = ORATE_DATA_DIR;
  train::TrainOptions options;
  options.max_steps = 3000;
  options.max_minutes = 5;
  int only_fold = -1;
  auto config = train::default_lip_config();
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string arg = argv[i];
    if (arg == "--data")
      data = argv[i + 1];
    else if (arg == "--steps")
      options.max_steps = std::atoi(argv[i + 1]);
    else if (arg == "--minutes")
      options.max_minutes = std::atof(argv[i + 1]);
    else if (arg == "--seed")
      options.seed = std::strtoull(argv[i + 1], nullptr, 10);
    else if (arg == "--fold")
      only_fold = std::atoi(argv[i + 1]);
    else if (arg == "--past-frames")
      config.past_frames = std::atoi(argv[i + 1]);
  }
  log::set_level(log::Level::error);
  const std::string dir = data + "/face/facegood";
  auto recordings = train::read_facegood(dir, config);
  const auto channels = face::active_mouth_channels();
  const int n = static_cast<int>(recordings.size());
  std::printf("## FACEGOOD, %d folds by recording (train 3, validate 1, test 1), audio only\n\n",
              n);
  std::printf(
      "Mean over the %zu active mouth channels; up to %d steps or %.0f min per fold, seed "
      "%llu.\n\n",
      channels.size(), options.max_steps, options.max_minutes,
      static_cast<unsigned long long>(options.seed));
  std::printf(
      "| held out | model | mean r | MSE | jawOpen r | mouthFunnel r | mouthPucker r | lag ms |\n"
      "|---|---|---|---|---|---|---|---|\n");
  Row sum[3];
  int folds = 0;
  // Per channel, summed over folds: r of the loudness model and of the learned one.
  std::vector<double> channel_r[2] = {std::vector<double>(channels.size()),
                                      std::vector<double>(channels.size())};
  for (int k = 0; k < n; ++k) {
    if (only_fold >= 0 && k != only_fold) continue;
    std::vector<train::Recording> train_set, validation;
    for (int j = 0; j < n; ++j) {
      if (j == k) continue;
      (j == (k + 1) % n ? validation : train_set)
          .push_back(recordings[static_cast<std::size_t>(j)]);
    }
    train::TrainReport report;
    auto weights = train::train_lip_model(train_set, validation, config, options, &report);
    face::LipModel model(weights);
    auto take =
        recordings[static_cast<std::size_t>(k)].name.substr(std::string("facegood/").size());
    auto truth = train::read_facegood_track(dir, take);
    speech::SpeechTrack speech;
    speech.audio = audio::load_audio(dir + "/wav/" + take + ".wav");
    auto learned = model.animate(speech, {});
    auto features = audio::extract_features(speech.audio, {});
    auto loudness = face::coarticulate_audio(features, {});
    // Mean pose: every training target frame's mean, held constant.
    auto mean_pose = face::FaceTrack::neutral(truth.fps, truth.frame_count);
    std::vector<double> mean(config.outputs.size());
    double frames = 0;
    for (const auto& r : train_set) {
      for (int i = 0; i < r.inputs.frame_count; ++i, ++frames)
        for (std::size_t c = 0; c < mean.size(); ++c)
          mean[c] += r.targets[static_cast<std::size_t>(i) * mean.size() + c];
    }
    for (int i = 0; i < mean_pose.frame_count; ++i)
      for (std::size_t c = 0; c < mean.size(); ++c)
        mean_pose.set(i, config.outputs[c], static_cast<float>(mean[c] / frames));
    auto loudness_comparison = face::compare_face_tracks(loudness, truth, channels);
    auto learned_comparison = face::compare_face_tracks(learned, truth, channels);
    for (std::size_t c = 0; c < channels.size(); ++c) {
      channel_r[0][c] += loudness_comparison.channels[c].pearson_r;
      channel_r[1][c] += learned_comparison.channels[c].pearson_r;
    }
    Row rows[3] = {row_of(face::compare_face_tracks(mean_pose, truth, channels)),
                   row_of(loudness_comparison), row_of(learned_comparison)};
    const char* names[3] = {"mean pose", "loudness (coarticulate_audio)", "learned, audio only"};
    for (int m = 0; m < 3; ++m) {
      print_row(take, names[m], rows[m]);
      sum[m].mean_r += rows[m].mean_r;
      sum[m].mse += rows[m].mse;
      sum[m].jaw_r += rows[m].jaw_r;
      sum[m].funnel_r += rows[m].funnel_r;
      sum[m].pucker_r += rows[m].pucker_r;
      sum[m].lag_ms += rows[m].lag_ms;
    }
    std::fprintf(stderr, "fold %s: %d steps (best %d), %.0f s\n", take.c_str(), report.steps,
                 report.best_step, report.seconds);
    ++folds;
    std::fflush(stdout);
  }
  const char* names[3] = {"mean pose", "loudness (coarticulate_audio)", "learned, audio only"};
  for (int m = 0; m < 3; ++m) {
    Row r = sum[m];
    for (double* v : {&r.mean_r, &r.mse, &r.jaw_r, &r.funnel_r, &r.pucker_r, &r.lag_ms})
      *v /= folds;
    print_row("**mean of folds**", names[m], r);
  }
  std::printf(
      "\nPearson r per channel, mean of folds:\n\n| channel | loudness | learned "
      "|\n|---|---|---|\n");
  for (std::size_t c = 0; c < channels.size(); ++c)
    std::printf("| %s | %.3f | %.3f |\n", std::string(face::name(channels[c])).c_str(),
                channel_r[0][c] / folds, channel_r[1][c] / folds);
  return 0;
}
