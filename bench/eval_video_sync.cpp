// Lip sync in the rendered video (issue 7's acceptance): renders sentences on the shared avatar
// to MP4, decodes the file again with the ffmpeg command-line tool (the video's luma and the
// muxed speech, exactly what a player gets) and measures, per video frame, how dark the mouth
// region is (an open mouth shows its dark inside). Reported: the lag that best lines up that
// mouth-opening signal with the jawOpen curve (the renderer's frame alignment) and with the
// decoded speech's loudness envelope (what a viewer sees against what they hear), next to the
// animation's own lag against the speech before any rendering; the bar is one frame.
//
//   build/bench/eval_video_sync [--data DIR] [--camera face] [--width 640 --height 360] [--keep DIR]
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "orate/avatar/posing.hpp"
#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/face/arkit.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/pipeline/avatar_animation.hpp"
#include "orate/pipeline/render_video.hpp"

namespace fs = std::filesystem;
using namespace orate;

namespace {

constexpr const char* kSentences[] = {
    "Hello everyone, and welcome back. Today we talk about maps, paper and people.",
    "Please wait a moment. I will be back in a minute, maybe two.",
    "Open the window, look outside, and tell me what you see. Is it raining again?",
    "My brother bought a big blue boat, but he never sails it. What a pity!",
};

// Reads a command's whole standard output.
std::vector<std::uint8_t> run(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) fail("cannot run: {}", command);
  std::vector<std::uint8_t> out;
  std::uint8_t buffer[1 << 16];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe.get())) > 0) out.insert(out.end(), buffer, buffer + n);
  return out;
}

std::vector<double> zscore(std::vector<double> v) {
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double var = 0.0;
  for (double x : v) var += (x - mean) * (x - mean);
  const double sd = std::sqrt(var / static_cast<double>(v.size())) + 1e-12;
  for (double& x : v) x = (x - mean) / sd;
  return v;
}

// Correlation of a[t] with b[t + lag]: a positive lag means b comes later than a.
double correlation_at(const std::vector<double>& a, const std::vector<double>& b, int lag) {
  double sum = 0.0;
  int n = 0;
  for (int t = 0; t < static_cast<int>(a.size()); ++t) {
    const int u = t + lag;
    if (u < 0 || u >= static_cast<int>(b.size())) continue;
    sum += a[static_cast<std::size_t>(t)] * b[static_cast<std::size_t>(u)];
    ++n;
  }
  return n ? sum / n : 0.0;
}

struct Lag {
  int frames = 0;
  double r = 0.0;
};
Lag best_lag(const std::vector<double>& a, const std::vector<double>& b, int reach) {
  const auto za = zscore(a), zb = zscore(b);
  Lag best{0, -2.0};
  for (int lag = -reach; lag <= reach; ++lag) {
    const double r = correlation_at(za, zb, lag);
    if (r > best.r) best = {lag, r};
  }
  return best;
}

// RMS of the speech in each frame's window.
std::vector<double> envelope(const std::vector<float>& samples, int rate, double fps, int frames) {
  std::vector<double> out(static_cast<std::size_t>(frames), 0.0);
  for (int f = 0; f < frames; ++f) {
    const auto a = static_cast<std::size_t>(f / fps * rate), b = static_cast<std::size_t>((f + 1) / fps * rate);
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = a; i < std::min(b, samples.size()); ++i, ++n) sum += double(samples[i]) * samples[i];
    out[static_cast<std::size_t>(f)] = n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path data = ORATE_DATA_DIR, keep;
  std::string camera = "face";
  int width = 640, height = 360;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--data" && i + 1 < argc) data = argv[++i];
    else if (arg == "--camera" && i + 1 < argc) camera = argv[++i];
    else if (arg == "--width" && i + 1 < argc) width = std::atoi(argv[++i]);
    else if (arg == "--height" && i + 1 < argc) height = std::atoi(argv[++i]);
    else if (arg == "--keep" && i + 1 < argc) keep = argv[++i];
    else {
      std::fprintf(stderr, "usage: eval_video_sync [--data DIR] [--camera face|upper|full] [--width W --height H] [--keep DIR]\n");
      return 2;
    }
  }
  log::set_level(log::Level::error);
  try {
    const avatar::Avatar avatar = avatar::load_avatar(data / "avatars/brunette-t.glb");
    const auto shot = render::shot_named(camera);
    if (!shot) fail("unknown camera '{}'", camera);
    // The mouth: the vertices of the head mesh that jawOpen moves most (the lower lip and chin).
    const auto jaw_refs = avatar.morph_targets_named("jawOpen");
    int head_mesh = -1, jaw_target = -1;
    for (const auto& ref : jaw_refs)
      if (avatar.meshes[static_cast<std::size_t>(ref.mesh)].name == "Wolf3D_Head") head_mesh = ref.mesh, jaw_target = ref.target;
    if (head_mesh < 0) fail("the avatar has no jawOpen on Wolf3D_Head");
    const auto& deltas = avatar.meshes[static_cast<std::size_t>(head_mesh)].primitives[0].targets[static_cast<std::size_t>(jaw_target)].position_deltas;
    float largest = 0.0f;
    for (const auto& d : deltas) largest = std::max(largest, d.norm());
    std::vector<std::size_t> mouth;
    for (std::size_t v = 0; v < deltas.size(); ++v)
      if (deltas[v].norm() > 0.5f * largest) mouth.push_back(v);

    fmt::print("Camera {} at {}x{}, H.264 (veryfast, CRF 20) + AAC, decoded with ffmpeg; lags in frames at 30 fps (+: the second signal comes later)\n\n", camera, width, height);
    fmt::print("| sentence | s | mouth pixels vs jawOpen: lag, r | jawOpen vs speech (animation): lag, r | mouth pixels vs decoded speech: lag, r | A/V offset added by the video | decoded speech vs the speech: lag ms |\n|---|---|---|---|---|---|---|\n");
    int worst = 0;
    for (std::size_t s = 0; s < std::size(kSentences); ++s) {
      pipeline::AnimateRequest request;
      request.analyze.text = kSentences[s];
      const auto performance = pipeline::animate(request);
      const auto animation = pipeline::avatar_animation(performance, avatar);
      pipeline::VideoRequest video;
      video.render.width = width;
      video.render.height = height;
      video.render.shot = *shot;
      const fs::path out = (keep.empty() ? fs::temp_directory_path() : keep) / fmt::format("sync_{}.mp4", s + 1);
      pipeline::render_video(performance, avatar, animation, video, out);

      // The mouth's box per frame: around the projected mouth vertices, padded by half its size.
      const auto cameras = pipeline::shot_cameras(avatar, animation, video.render);
      std::vector<avatar::PosedMesh> posed;
      const auto gray = run(fmt::format("ffmpeg -v error -i '{}' -f rawvideo -pix_fmt gray -", out.string()));
      const std::size_t frame_bytes = static_cast<std::size_t>(width) * height;
      const int decoded = static_cast<int>(gray.size() / frame_bytes);
      const int frames = std::min(decoded, animation.frames);
      std::vector<double> darkness, jaw;
      for (int f = 0; f < frames; ++f) {
        const auto frame = avatar::frame_of(avatar, animation, f);
        avatar::pose_meshes(avatar, frame, posed);
        float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
        for (std::size_t v : mouth) {
          const auto p = cameras[static_cast<std::size_t>(f)].project(posed[static_cast<std::size_t>(head_mesh)].primitives[0].positions[v], width, height);
          x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
        }
        const float pad_x = 0.5f * (x1 - x0), pad_y = 0.5f * (y1 - y0);
        const int a = std::clamp(static_cast<int>(x0 - pad_x), 0, width - 1), b = std::clamp(static_cast<int>(x1 + pad_x), 0, width - 1);
        const int c = std::clamp(static_cast<int>(y0 - pad_y), 0, height - 1), d = std::clamp(static_cast<int>(y1 + pad_y), 0, height - 1);
        double sum = 0.0;
        int n = 0;
        for (int y = c; y <= d; ++y)
          for (int x = a; x <= b; ++x, ++n) sum += gray[static_cast<std::size_t>(f) * frame_bytes + static_cast<std::size_t>(y) * width + x];
        darkness.push_back(n ? 255.0 - sum / n : 0.0);
        jaw.push_back(performance.face.at(std::min(f, performance.face.frame_count - 1), face::BlendShape::jawOpen));
      }
      const auto pcm = run(fmt::format("ffmpeg -v error -i '{}' -f f32le -ac 1 -ar 16000 -", out.string()));
      std::vector<float> decoded_audio(pcm.size() / 4);
      std::memcpy(decoded_audio.data(), pcm.data(), decoded_audio.size() * 4);
      const auto& speech = performance.analysis.speech.audio;
      const auto heard = envelope(decoded_audio, 16000, animation.fps, frames);
      const auto original = envelope(speech.samples, speech.sample_rate, animation.fps, frames);
      const Lag render_lag = best_lag(jaw, darkness, 5);
      const Lag model_lag = best_lag(original, jaw, 10);
      const Lag seen_lag = best_lag(heard, darkness, 10);
      const int added = seen_lag.frames - model_lag.frames;
      // The muxed speech against the speech itself, on 5 ms loudness windows: the audio's own
      // offset in the file, at a finer grain than a frame.
      const int windows = static_cast<int>(speech.duration() * 200.0);
      const Lag audio_lag = best_lag(envelope(speech.samples, speech.sample_rate, 200.0, windows),
                                     envelope(decoded_audio, 16000, 200.0, windows), 40);
      worst = std::max(worst, std::abs(added));
      fmt::print("| {} | {:.1f} | {:+d}, {:.2f} | {:+d}, {:.2f} | {:+d}, {:.2f} | {:+d} frames | {:+d} (r {:.3f}) |\n",
                 s + 1, speech.duration(), render_lag.frames, render_lag.r, model_lag.frames,
                 model_lag.r, seen_lag.frames, seen_lag.r, added, audio_lag.frames * 5, audio_lag.r);
      if (keep.empty()) fs::remove(out);
    }
    fmt::print("\nLargest A/V offset added by rendering, encoding and muxing: {} frame(s) (bar: 1)\n", worst);
  } catch (const Error& e) {
    std::fprintf(stderr, "eval_video_sync: %s\n", e.what());
    return 1;
  }
  return 0;
}
