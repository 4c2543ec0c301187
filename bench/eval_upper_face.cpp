// The learned upper face on held-out data, for docs/benchmarks.md: the committed weights (or
// --weights FILE) run by the Eigen runtime on the synthetic corpus's held-out sentence groups
// (every voice), against the prosody upper face's tracks for that speech drawn with seeds the
// training never used. Mean SSIM (face::mean_window_ssim: 1 s windows every 0.5 s, frames x the
// 11 channels as one image, the loss's definition) and MSE of: the learned model, the constant
// pose (the training targets' mean, stored in the weights), and for reference the prosody model
// itself with another seed. Then per-channel motion statistics of the learned model, the prosody
// targets and the Live Link capture alex_rom_3.csv (found through ORATE_DATA_DIR), and speed.
// Prints Markdown.
//
//   eval_upper_face [--weights FILE] [--groups 008,009] [--seeds 11,12,13] [--data DIR]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/face/livelink_csv.hpp"
#include "orate/face/upper_face_model.hpp"
#include "orate/train/upper_face_training.hpp"

using namespace orate;

namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == ',') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else {
      item += text[i];
    }
  }
  return out;
}

double mse(const std::vector<float>& a, const std::vector<float>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return sum / static_cast<double>(a.size());
}

struct Score {
  double ssim = 0, mse = 0;
  int count = 0;
  void add(const std::vector<float>& predicted, const std::vector<float>& target, int channels) {
    ssim += face::mean_window_ssim(predicted, target, channels);
    mse += ::mse(predicted, target);
    ++count;
  }
};

// Per channel over frame-major tracks at `fps`: mean, standard deviation, mean |velocity| (/s).
struct Motion {
  std::vector<double> sum, sum2, speed;
  double frames = 0, steps = 0;
  explicit Motion(std::size_t channels) : sum(channels), sum2(channels), speed(channels) {}
  void add(const std::vector<float>& track, std::size_t channels, double fps) {
    const std::size_t n = track.size() / channels;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < channels; ++k) {
        const double v = track[i * channels + k];
        sum[k] += v, sum2[k] += v * v;
        if (i > 0) speed[k] += std::abs(v - track[(i - 1) * channels + k]) * fps;
      }
    frames += static_cast<double>(n);
    steps += static_cast<double>(n - 1);
  }
  double mean(std::size_t k) const { return sum[k] / frames; }
  double stddev(std::size_t k) const {
    return std::sqrt(std::max(0.0, sum2[k] / frames - mean(k) * mean(k)));
  }
  double velocity(std::size_t k) const { return speed[k] / steps; }
};

}  // namespace

int main(int argc, char** argv) {
  log::set_level(log::Level::warn);
  std::filesystem::path weights_file =
      std::filesystem::path(ORATE_SOURCE_DIR) / "assets/models/upper_face.oupf";
  std::string data = ORATE_DATA_DIR;
  if (const char* env = std::getenv("ORATE_DATA_DIR"); env && *env) data = env;
  std::vector<std::string> groups = {"008", "009"};
  std::vector<std::uint64_t> seeds = {11, 12, 13};
  for (int i = 1; i + 1 < argc; i += 2) {
    std::string arg = argv[i];
    if (arg == "--weights")
      weights_file = argv[i + 1];
    else if (arg == "--groups")
      groups = split_list(argv[i + 1]);
    else if (arg == "--seeds") {
      seeds.clear();
      for (const auto& s : split_list(argv[i + 1])) seeds.push_back(std::stoull(s));
    } else if (arg == "--data")
      data = argv[i + 1];
    else {
      std::fprintf(stderr, "eval_upper_face: unknown option %s\n", arg.c_str());
      return 2;
    }
  }
  try {
    const auto model = face::LearnedUpperFace::load(weights_file);
    const auto& config = model.config();
    const auto& weights = model.weights();
    const int channels = static_cast<int>(config.outputs.size());
    std::printf("weights: %s (%s)\n\n", weights_file.filename().string().c_str(),
                config.description.c_str());

    // The held-out data: the prosody model's tracks (fresh seeds) for the held-out groups.
    train::UpperFaceCorpusOptions corpus_options;
    corpus_options.seeds = seeds;
    auto corpus = train::upper_face_corpus(config, corpus_options);
    std::erase_if(corpus, [&](const train::UpperFaceRecording& r) {
      return std::find(groups.begin(), groups.end(), r.group) == groups.end();
    });
    if (corpus.empty()) fail("no recording in the held-out groups");
    double seconds = 0;
    for (const auto& r : corpus) seconds += r.inputs.frame_count / config.fps;

    Score learned, constant, prosody_other;
    Motion learned_motion(config.outputs.size()), target_motion(config.outputs.size());
    double run_seconds = 0;
    const face::ProsodyUpperFace prosody;
    for (std::size_t i = 0; i < corpus.size(); ++i) {
      const auto& r = corpus[i];
      const int frames = r.inputs.frame_count;
      const auto started = std::chrono::steady_clock::now();
      auto predicted = model.run(r.inputs, face::upper_face_noise(weights, frames, 100 + i));
      run_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      learned.add(predicted, r.targets, channels);
      learned_motion.add(predicted, config.outputs.size(), config.fps);
      target_motion.add(r.targets, config.outputs.size(), config.fps);
      std::vector<float> mean_pose;
      for (int f = 0; f < frames; ++f)
        mean_pose.insert(mean_pose.end(), weights.pose_mean.begin(), weights.pose_mean.end());
      constant.add(mean_pose, r.targets, channels);
      // The same utterance's recording with the next seed: the prosody model against itself.
      const std::size_t n = seeds.size(), utterance = i / n;
      const auto& other = corpus[utterance * n + (i % n + 1) % n];
      prosody_other.add(other.targets, r.targets, channels);
    }
    std::printf(
        "held-out sentence groups %s of the synthetic corpus, every voice: %zu recordings "
        "(%zu utterances x %zu prosody seeds), %.1f minutes of speech\n\n",
        [&] {
          std::string g;
          for (const auto& s : groups) g += (g.empty() ? "" : ", ") + s;
          return g;
        }()
            .c_str(),
        corpus.size(), corpus.size() / seeds.size(), seeds.size(), seconds / 60);
    std::printf("| upper face | mean SSIM (eq. 2) | MSE |\n|---|---|---|\n");
    auto row = [](const char* name, const Score& s) {
      std::printf("| %s | %.3f | %.5f |\n", name, s.ssim / s.count, s.mse / s.count);
    };
    row("learned model", learned);
    row("constant pose (training mean)", constant);
    row("prosody model, another seed (reference)", prosody_other);
    std::printf("| prosody target itself | 1.000 | 0.00000 |\n");

    // Motion statistics against the capture.
    std::vector<float> rom;
    double rom_fps = 0;
    auto rom_file = std::filesystem::path(data) / "face/livelink/alex_rom_3.csv";
    if (std::filesystem::exists(rom_file)) {
      auto track = face::read_livelink_csv(rom_file);
      rom_fps = track.fps;
      for (int f = 0; f < track.frame_count; ++f)
        for (auto shape : config.outputs) rom.push_back(track.at(f, shape));
    }
    Motion rom_motion(config.outputs.size());
    if (!rom.empty()) rom_motion.add(rom, config.outputs.size(), rom_fps);
    std::printf(
        "\nper channel: mean / standard deviation / mean |velocity| (per second) of the learned "
        "model and the prosody targets on the held-out data%s\n\n",
        rom.empty() ? "" : ", and of alex_rom_3.csv (a range-of-motion capture, not speech)");
    std::printf("| channel | learned | prosody targets |%s\n|---|---|---|%s\n",
                rom.empty() ? "" : " alex_rom_3 |", rom.empty() ? "" : "---|");
    for (std::size_t k = 0; k < config.outputs.size(); ++k) {
      std::printf("| %s | %.3f / %.3f / %.2f | %.3f / %.3f / %.2f |",
                  std::string(face::name(config.outputs[k])).c_str(), learned_motion.mean(k),
                  learned_motion.stddev(k), learned_motion.velocity(k), target_motion.mean(k),
                  target_motion.stddev(k), target_motion.velocity(k));
      if (!rom.empty())
        std::printf(" %.3f / %.3f / %.2f |", rom_motion.mean(k), rom_motion.stddev(k),
                    rom_motion.velocity(k));
      std::printf("\n");
    }
    std::printf(
        "\nspeed: the learned rollout takes %.1f ms per minute of speech (features not "
        "included)\n",
        1000.0 * run_seconds / (seconds / 60));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_upper_face: %s\n", e.what());
    return 1;
  }
  return 0;
}
