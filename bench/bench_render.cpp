// Rendering speed on the shared Ready Player Me avatar, printed as Markdown tables: frames per
// second of posing + drawing + read-back for each camera and size, then render + encode of 60 s
// of speech to MP4 (the bar: at least 1.0x real time at 1280x720, upper camera), with
// the process's peak memory.
//
//   build/bench/bench_render [--data DIR] [--frames 150] [--seconds 60] [--aa fxaa] [--preset veryfast]
//                      [--keep out.mp4]
#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "orate/avatar/avatar.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/body/build.hpp"
#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/pipeline/avatar_animation.hpp"
#include "orate/pipeline/render_video.hpp"
#include "orate/render/gl_context.hpp"

namespace fs = std::filesystem;
using namespace orate;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kParagraph =
    "Good morning, and thank you all for coming. Today I want to talk about three ideas that "
    "changed how we build our products. The first idea is simple: listen to the people who use "
    "them. We used to guess, and we were often wrong. The second idea is to make small steps, "
    "one at a time, and to measure each one. Big plans look good on paper, but small steps get "
    "things done. The third idea is the hardest one. Be honest about what does not work, and "
    "stop doing it. So, what does this mean for you? It means that your voice matters here. If "
    "you see a problem, tell us. If you have an idea, share it. We will not always agree, but we "
    "will always listen. Thank you very much, and I am happy to take your questions now.";

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path data = ORATE_DATA_DIR;
  int frames = 150;
  std::string aa = "fxaa";
  double seconds = 60.0;
  fs::path keep;
  std::string preset = "veryfast";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--data" && i + 1 < argc) data = argv[++i];
    else if (arg == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (arg == "--seconds" && i + 1 < argc) seconds = std::atof(argv[++i]);
    else if (arg == "--aa" && i + 1 < argc) aa = argv[++i];
    else if (arg == "--keep" && i + 1 < argc) keep = argv[++i];
    else if (arg == "--preset" && i + 1 < argc) preset = argv[++i];
    else {
      std::fprintf(stderr, "usage: bench_render [--data DIR] [--frames N] [--seconds S] [--aa fxaa|msaa|off] [--preset P] [--keep out.mp4]\n");
      return 2;
    }
  }
  log::set_level(log::Level::error);
  try {
    const avatar::Avatar avatar = avatar::load_avatar(data / "avatars/brunette-t.glb");
    body::BuildOptions build;
    build.annotations = fs::path(ORATE_SOURCE_DIR) / "tests/data/motion-db/bandai.annotations.json";
    build.skeleton_source = "zeggs/067_Speech_2_x_1_0.bvh";
    const body::MotionDatabase db = body::build_motion_database(data / "mocap", build);
    // The paragraph, repeated to the length asked for.
    std::string text = kParagraph;
    pipeline::AnimateRequest request;
    request.motion_database = &db;
    pipeline::Performance performance;
    for (;;) {
      request.analyze.text = text;
      performance = pipeline::animate(request);
      if (performance.analysis.speech.audio.duration() >= seconds || text.size() > 20000) break;
      text += std::string(" ") + kParagraph;
    }
    const auto animation = pipeline::avatar_animation(performance, avatar);
    const int wanted = static_cast<int>(seconds * animation.fps);
    const std::string renderer = render::GlContext::create()->info().renderer;
    const auto antialias = render::antialias_named(aa);
    if (!antialias) fail("unknown antialiasing '{}'", aa);
    fmt::print("Renderer: {}; avatar {} ({} triangles); antialiasing {}\n\n", renderer,
               avatar.source, avatar.triangle_count(), aa);

    fmt::print("| camera | size | pose ms | draw + read-back ms | fps |\n|---|---|---|---|---|\n");
    const std::pair<int, int> sizes[] = {{640, 360}, {1280, 720}, {1920, 1080}};
    for (render::Shot shot : {render::Shot::upper, render::Shot::full, render::Shot::face})
      for (auto [width, height] : sizes) {
        const auto context = render::GlContext::create();
        render::RenderOptions options;
        options.width = width;
        options.height = height;
        options.antialias = *antialias;
        options.shot = shot;
        render::AvatarRenderer drawer(avatar, options);
        std::vector<avatar::PosedMesh> posed;
        std::vector<std::uint8_t> rgba(drawer.frame_bytes());
        double pose = 0.0, draw = 0.0;
        const int n = std::min(frames, animation.frames);
        for (int f = 0; f < n; ++f) {
          auto start = Clock::now();
          const auto frame = avatar::frame_of(avatar, animation, f);
          avatar::pose_meshes(avatar, frame, posed);
          pose += seconds_since(start);
          start = Clock::now();
          drawer.render(frame, posed, rgba);
          draw += seconds_since(start);
        }
        fmt::print("| {} | {}x{} | {:.2f} | {:.1f} | {:.1f} |\n", render::to_string(shot), width,
                   height, 1000.0 * pose / n, 1000.0 * draw / n, n / (pose + draw));
      }

    const fs::path out = keep.empty() ? fs::temp_directory_path() / "orate_bench_render.mp4" : keep;
    pipeline::VideoRequest video;
    video.render.antialias = *antialias;
    video.preset = preset;
    // The first `seconds` of animation and speech (the writer would hold the last frame until
    // the speech ends).
    auto trimmed = animation;
    trimmed.frames = std::min(animation.frames, wanted);
    auto& samples_kept = performance.analysis.speech.audio.samples;
    samples_kept.resize(std::min(samples_kept.size(),
                                 static_cast<std::size_t>(trimmed.frames / trimmed.fps *
                                                          performance.analysis.speech.audio.sample_rate)));
    const auto start = Clock::now();
    pipeline::render_video(performance, avatar, trimmed, video, out);
    const double taken = seconds_since(start);
    const double length = trimmed.frames / trimmed.fps;
    fmt::print("\nRender + encode, 1280x720 upper camera, {:.1f} s of speech ({} frames), x264 {} "
               "CRF {}: {:.1f} s, {:.1f} fps, {:.2f}x real time; peak memory {:.0f} MB; {:.1f} MB file\n",
               length, trimmed.frames, video.preset, video.crf, taken, trimmed.frames / taken,
               length / taken, peak_rss_mb(), static_cast<double>(fs::file_size(out)) / 1e6);
    if (keep.empty()) fs::remove(out);
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
  }
  return 0;
}
