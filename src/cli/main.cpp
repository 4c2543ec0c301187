// orate: text and speech to avatar animation. This file only parses options and calls
// pipeline/; every error reaches the user as one line on stderr and a non-zero exit status.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <map>

#include "orate/audio/audio.hpp"
#include "orate/avatar/default_avatar.hpp"
#include "orate/avatar/info.hpp"
#include "orate/body/build.hpp"
#include "orate/body/gesture_realiser.hpp"
#include "orate/body/motion_database.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/log.hpp"
#include "orate/core/progress.hpp"
#include "orate/core/strings.hpp"
#include "orate/face/livelink_csv.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/pipeline/analyze.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/pipeline/avatar_animation.hpp"
#include "orate/pipeline/body_eval.hpp"
#include "orate/pipeline/default_avatar.hpp"
#include "orate/pipeline/default_motion_database.hpp"
#include "orate/pipeline/gesture_sheet.hpp"
#include "orate/pipeline/render_video.hpp"
#include "orate/render/contact_sheet.hpp"
#include "orate/render/gl_context.hpp"
#include "orate/server/server.hpp"
#include "orate/speech/tts.hpp"
#include "face_commands.hpp"

namespace fs = std::filesystem;
using namespace orate;

namespace {

// Exit codes: 0 success, 1 the input or the work failed, 2 the command line is wrong.
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// motion-db build warns when the graph pruning drops more than this fraction of the motion.
constexpr double kKeptMotionWarning = 0.25;

// Text files are read up to this size; synthesis itself takes at most speech::kMaxTextBytes.
constexpr std::size_t kMaxTextFileBytes = 16 * 1024 * 1024;
// Performance JSON files are read up to this size (an hour at 30 fps is about 200 MB).
constexpr std::size_t kMaxPerformanceBytes = std::size_t{1} << 30;

struct TextInput {
  std::string text;
  std::string text_file;
  bool given = false;  // --text or --text-file appeared (even with an empty value)
  std::string name = "--text";  // what errors call the text itself (orate say: TEXT)
};

void add_text_options(CLI::App& command, TextInput& input, bool required) {
  auto* group = command.add_option_group("text", "the words to speak or the transcript, with "
                                                 "inline markup (docs/markup.md)");
  auto mark = [&input](const std::string&) { input.given = true; };
  auto* text = group->add_option("--text", input.text, "the text itself")->each(mark);
  auto* file = group->add_option("--text-file", input.text_file, "a UTF-8 text file")->each(mark);
  text->excludes(file);
  if (required) group->require_option(1);
}

// Returns the text and a name for it in error messages.
std::pair<std::string, std::string> read_text(const TextInput& input) {
  if (!input.text_file.empty())
    return {read_text_file(input.text_file, kMaxTextFileBytes), input.text_file};
  return {input.text, input.name};
}

std::string extension_of(const std::string& path) {
  return ascii_lower(fs::path(path).extension().string());
}

// Checks every output before any work is done, so a bad path fails fast and leaves nothing.
void check_outputs(const std::vector<std::string>& outputs, const std::vector<std::string>& formats,
                   const std::string& command) {
  if (outputs.empty()) fail("{}: give an output file with -o", command);
  for (const auto& output : outputs) {
    auto ext = extension_of(output);
    if (std::find(formats.begin(), formats.end(), ext) == formats.end()) {
      std::string list;
      for (const auto& f : formats) list += (list.empty() ? "" : ", ") + f;
      fail("{}: unsupported output format '{}' for {} (supported: {})", output,
           ext.empty() ? "(none)" : ext, command, list);
    }
    AtomicOutput probe(output);  // checks the folder; writes nothing
  }
}

void write_outputs(const std::vector<std::string>& outputs, const pipeline::Analysis& analysis,
                   const pipeline::JsonOptions& json_options) {
  for (const auto& output : outputs) {
    auto ext = extension_of(output);
    if (ext == ".json") {
      write_text_file(output, pipeline::to_json(analysis, json_options).dump(2) + "\n");
    } else if (ext == ".wav") {
      audio::write_wav(output, analysis.speech.audio);
    }
  }
}

void write_performance(const std::vector<std::string>& outputs,
                       const pipeline::Performance& performance,
                       const pipeline::JsonOptions& json_options) {
  for (const auto& output : outputs) {
    auto ext = extension_of(output);
    if (ext == ".json") {
      write_text_file(output, pipeline::to_json(performance, json_options).dump(2) + "\n");
    } else if (ext == ".csv") {
      face::write_livelink_csv(output, performance.face);
    } else if (ext == ".wav") {
      audio::write_wav(output, performance.analysis.speech.audio);
    } else if (ext == ".bvh") {
      motion::write_bvh(output, performance.body.value().clip);
    }
  }
}

speech::TtsEngine engine_named(const std::string& name) {
  if (name == "espeak") return speech::TtsEngine::espeak;
  if (name == "flite") return speech::TtsEngine::flite;
  fail("unknown TTS engine '{}' (engines: espeak, flite)", name);
}

speech::AlignMethod method_named(const std::string& name) {
  if (name == "auto") return speech::AlignMethod::automatic;
  if (name == "acoustic") return speech::AlignMethod::acoustic;
  if (name == "dtw") return speech::AlignMethod::dtw;
  fail("unknown alignment method '{}' (methods: auto, acoustic, dtw)", name);
}

struct Options {
  TextInput text;
  std::string audio;
  std::string language;
  std::string voice;
  std::string engine = "espeak";
  int rate = 175;
  int pitch = 50;
  double fps = 30.0;
  std::string method = "auto";
  double min_confidence = 0.5;
  bool allow_mismatch = false;
  bool spectral = false;
  bool no_markup = false;
  std::vector<std::string> outputs;
  std::string timeline;
  bool list_languages = false;
  bool list_voices = false;
  std::string motion_db;
  bool no_body = false;
  std::string avatar;
  std::uint64_t seed = 0;
  double temperature = 0.1;
  // video (orate render / say, .mp4 and .png outputs)
  std::string camera = "upper";
  int width = 1280;
  int height = 720;
  std::string antialias = "fxaa";
  std::string background = "#eeeef2";
  std::string background_image;
  bool no_floor = false;
  int crf = 20;
  std::string preset = "veryfast";
  std::string frames_dir;
  std::optional<double> still_at;
  std::string sheet;
};

// "#rrggbb" or "rrggbb" as sRGB in [0, 1].
Eigen::Vector3f parse_colour(const std::string& text) {
  const std::string hex = !text.empty() && text[0] == '#' ? text.substr(1) : text;
  if (hex.size() != 6 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    fail("--background '{}' is not a colour like #eeeef2", text);
  Eigen::Vector3f colour;
  for (int c = 0; c < 3; ++c)
    colour[c] = static_cast<float>(std::stoi(hex.substr(static_cast<std::size_t>(2 * c), 2), nullptr, 16)) / 255.0f;
  return colour;
}

// 1 to `most` decimal digits and nothing else.
bool is_digits(const std::string& text, std::size_t most) {
  return !text.empty() && text.size() <= most && text.find_first_not_of("0123456789") == std::string::npos;
}

// "WxH" (1280x720) as width and height; their ranges are render::check's.
std::optional<std::pair<int, int>> parse_size(const std::string& text) {
  const std::size_t x = text.find_first_of("xX");
  if (x == std::string::npos) return std::nullopt;
  const std::string width = text.substr(0, x), height = text.substr(x + 1);
  if (!is_digits(width, 6) || !is_digits(height, 6)) return std::nullopt;
  return std::pair{std::stoi(width), std::stoi(height)};
}

// A seed: digits only (CLI11 would take "-5" into an unsigned option as 2^64 - 5).
const CLI::Validator kSeed(
    [](std::string& text) {
      return is_digits(text, 20) ? std::string() : "'" + text + "' is not a whole number 0 or more";
    },
    "UINT");

void add_markup_option(CLI::App& command, Options& o) {
  command.add_flag("--no-markup", o.no_markup,
                   "take the text literally: [..], *..* and <..> are not markup");
}

void add_voice_options(CLI::App& command, Options& o) {
  command.add_option("--lang", o.language,
                     "language (espeak code: en-us, cmn, de, ...); "
                     "default: detected from the text");
  command.add_option("--voice", o.voice,
                     "espeak voice variant (f3, m1, ...) or flite voice "
                     "(slt, kal); default: the language's own");
  command.add_option("--engine", o.engine, "TTS engine: espeak or flite (English)")
      ->capture_default_str();
  command.add_option("--rate", o.rate, "speaking rate in words per minute [80, 450]")
      ->capture_default_str();
  command.add_option("--pitch", o.pitch, "base pitch [0, 100]")->capture_default_str();
}

void add_align_options(CLI::App& command, Options& o) {
  command.add_option("--method", o.method, "alignment method: auto, acoustic (English) or dtw")
      ->capture_default_str();
  command
      .add_option("--min-confidence", o.min_confidence,
                  "below this alignment confidence the transcript is taken not to match "
                  "[0, 1]")
      ->capture_default_str();
  command.add_flag("--allow-mismatch", o.allow_mismatch,
                   "warn instead of failing when the transcript does not match the audio");
}

void add_video_options(CLI::App& command, Options& o);

constexpr const char* kVideoOutputs = "video.mp4, still.png (and any animate output); repeatable";

// The options animate, render and say share: speech, lips, body, avatar, video, outputs.
void add_animation_options(CLI::App& command, Options& o, const char* outputs) {
  add_markup_option(command, o);
  command.add_option("--audio", o.audio, "speech: WAV, FLAC, OGG or MP3 (else synthesised)");
  add_voice_options(command, o);
  add_align_options(command, o);
  cli::add_lip_model_options(command);
  command.add_option("--fps", o.fps, "animation (and video) frames per second (0, 240]")
      ->capture_default_str();
  command.add_option("--motion-db", o.motion_db,
                     "gesture database (orate motion-db build) for body motion; default: the "
                     "built-in gesture library");
  command.add_flag("--no-body", o.no_body, "face only: no body motion (and no .bvh output)");
  command.add_option("--avatar", o.avatar,
                     "avatar (.glb, .vrm) for .glb, .mp4 and .png outputs; default: the built-in "
                     "avatar");
  command.add_option("--seed", o.seed,
                     "seed of the body and face motion: another seed, another valid motion")
      ->check(kSeed)
      ->capture_default_str();
  command.add_option("--temperature", o.temperature,
                     "body motion diversity [0, 10]: 0 always picks the best path")
      ->capture_default_str();
  add_video_options(command, o);
  command.add_option("-o,--output", o.outputs, outputs)->required();
}

void add_video_options(CLI::App& command, Options& o) {
  command.add_option("--camera", o.camera, "shot: upper (head to hips), full or face")
      ->capture_default_str();
  auto* width = command.add_option("--width", o.width, "video width in pixels, even [16, 7680]")
                    ->capture_default_str();
  auto* height = command.add_option("--height", o.height, "video height in pixels, even [16, 4320]")
                     ->capture_default_str();
  command
      .add_option_function<std::string>(
          "--size",
          [&o](const std::string& size) {
            const auto parsed = parse_size(size);
            if (!parsed) throw CLI::ValidationError("--size", "'" + size + "' is not a size like 1280x720");
            std::tie(o.width, o.height) = *parsed;
          },
          "video size WxH (1280x720), for --width and --height")
      ->type_name("WxH")
      ->excludes(width)
      ->excludes(height);
  command.add_option("--aa", o.antialias,
                     "antialiasing: fxaa, msaa (4x: smoother, about 2.5x slower) or off")
      ->capture_default_str();
  command.add_option("--background", o.background, "background colour, #rrggbb")->capture_default_str();
  command.add_option("--background-image", o.background_image,
                     "background image (PNG or JPEG), scaled to cover the frame");
  command.add_flag("--no-floor", o.no_floor, "no floor and contact shadow");
  command.add_option("--crf", o.crf, "H.264 quality [0, 51], lower is better")->capture_default_str();
  command.add_option("--preset", o.preset, "x264 preset, ultrafast ... veryslow")->capture_default_str();
  command.add_option("--frames", o.frames_dir, "also write every frame as PNG into this folder");
  command.add_option("--sheet", o.sheet,
                     "also a contact sheet (.png) of the frames at the semantic words' strokes");
  command.add_option("--still-at", o.still_at,
                     "time of the .png output's frame, seconds (default: a third of the way in)");
}

pipeline::AnalyzeRequest make_request(const Options& o, bool with_audio) {
  pipeline::AnalyzeRequest request;
  auto [text, name] = read_text(o.text);
  // The text is checked once its markup is removed (pipeline::analyze).
  request.require_text = o.text.given || !with_audio || o.audio.empty();
  request.text = text;
  request.text_name = name;
  request.markup = !o.no_markup;
  request.language = o.language;
  request.tts.engine = engine_named(o.engine);
  request.tts.voice = o.voice;
  request.tts.rate_wpm = o.rate;
  request.tts.pitch = o.pitch;
  request.align.method = method_named(o.method);
  request.align.min_confidence = o.min_confidence;
  request.align.strict = !o.allow_mismatch;
  request.features.fps = o.fps;
  if (with_audio && !o.audio.empty()) request.audio = audio::load_audio(o.audio);
  return request;
}

// animate, render and say: one performance, every output asked for.
void run_animation(const Options& o, const std::string& command, bool quiet) {
  check_outputs(o.outputs, {".csv", ".bvh", ".glb", ".json", ".wav", ".mp4", ".png"}, command);
  if (!o.text.given && o.audio.empty()) fail("{}: give --text, --text-file or --audio", command);
  bool needs_avatar = false, video = false, still = false;
  for (const auto& output : o.outputs) {
    const auto ext = extension_of(output);
    still |= ext == ".png";
    if (ext == ".bvh" && o.no_body) fail("{}: a .bvh output is body motion, which --no-body leaves out", output);
    needs_avatar |= ext == ".glb" || ext == ".mp4" || ext == ".png";
    video |= ext == ".mp4" || ext == ".png";
  }
  if (!o.sheet.empty()) {
    check_outputs({o.sheet}, {".png"}, "--sheet");
    needs_avatar = video = true;
  }
  // Everything a video needs is checked before the speech is made.
  pipeline::VideoRequest video_request;
  if (video) {
    const auto shot = render::shot_named(o.camera);
    if (!shot) fail("{}: unknown camera '{}' (cameras: upper, full, face)", command, o.camera);
    if (*shot != render::Shot::face && o.no_body)
      fail("{}: the {} shot shows the body, which --no-body leaves out: --camera face", command,
           o.camera);
    auto& r = video_request.render;
    r.width = o.width;
    r.height = o.height;
    const auto antialias = render::antialias_named(o.antialias);
    if (!antialias) fail("{}: unknown antialiasing '{}' (fxaa, msaa, off)", command, o.antialias);
    r.antialias = *antialias;
    r.shot = *shot;
    r.background = parse_colour(o.background);
    r.floor = !o.no_floor;
    if (!o.background_image.empty()) r.background_image = render::load_image(o.background_image);
    render::check(r);
    video_request.crf = o.crf;
    video_request.preset = o.preset;
    video_request.frames_dir = o.frames_dir;
    if (!o.frames_dir.empty()) {
      // Made when rendering starts; an impossible folder fails here, before anything is written.
      const fs::path dir(o.frames_dir);
      std::error_code error;
      const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
      if (fs::exists(dir, error) ? !fs::is_directory(dir, error) : !fs::is_directory(parent, error))
        fail("--frames {}: {}", o.frames_dir,
             fs::exists(dir, error) ? "a file of that name exists" : "its folder does not exist");
    }
    if (o.still_at && !(*o.still_at >= 0.0 && std::isfinite(*o.still_at)))
      fail("--still-at {}: give a time in seconds, 0 or more", *o.still_at);
    for (const auto& output : o.outputs)
      if (extension_of(output) == ".mp4")
        video::check_options(output, pipeline::video_options(video_request, o.fps));
  }
  std::optional<avatar::Avatar> avatar_model;
  if (needs_avatar) {
    avatar_model = o.avatar.empty() ? pipeline::load_default_avatar() : avatar::load_avatar(o.avatar);
    if (video) {
      avatar::require_skinned(*avatar_model);
      avatar::require_humanoid(*avatar_model);
    }
  }
  pipeline::AnimateRequest request;
  request.analyze = make_request(o, true);
  request.face.seed = o.seed;
  cli::apply_lip_model_options(request);
  if (!o.motion_db.empty() && o.no_body) fail("{}: --motion-db and --no-body contradict each other", command);
  std::optional<body::MotionDatabase> db;
  if (!o.no_body) {
    if (!o.motion_db.empty()) db = body::load_motion_database(o.motion_db);
    request.motion_database = db ? &*db : &pipeline::default_motion_database();
    request.body.retrieval.seed = o.seed;
    request.body.retrieval.temperature = o.temperature;
  }
  const auto performance = pipeline::animate(request);
  const double duration = performance.analysis.speech.audio.duration();
  if (still && o.still_at && *o.still_at > duration + 0.5 / o.fps)
    fail("--still-at {}: past the end of the speech ({:.2f} s)", *o.still_at, duration);
  // The avatar's animation first: what cannot go onto the avatar fails before any output.
  std::optional<avatar::AvatarAnimation> on_avatar;
  if (avatar_model) on_avatar = pipeline::avatar_animation(performance, *avatar_model);
  if (!o.sheet.empty() && std::none_of(performance.analysis.semantic.begin(),
                                       performance.analysis.semantic.end(),
                                       [](const auto& tag) { return tag.timed; }))
    fail("{}: the speech has no semantic words to show", o.sheet);
  pipeline::JsonOptions json;
  json.spectral_features = o.spectral;
  write_performance(o.outputs, performance, json);
  for (const auto& output : o.outputs) {
    const auto ext = extension_of(output);
    if (ext == ".glb") avatar::write_animated_glb(*avatar_model, *on_avatar, output);
    if (ext == ".png")
      pipeline::render_still(*avatar_model, *on_avatar, video_request.render,
                             o.still_at.value_or(duration / 3.0), output);
  }
  if (!o.sheet.empty()) {
    // Tiles 480 pixels wide in the video's shape.
    render::RenderOptions tile = video_request.render;
    tile.width = 480;
    tile.height = std::max(16, 2 * static_cast<int>(std::lround(240.0 * video_request.render.height /
                                                                video_request.render.width)));
    pipeline::render_word_sheet(performance, *avatar_model, *on_avatar, tile, 4, o.sheet);
  }
  for (const auto& output : o.outputs) {
    if (extension_of(output) != ".mp4") continue;
    Progress progress(fs::path(output).filename().string(), on_avatar->frames, "frames",
                      quiet ? Progress::Mode::off : Progress::Mode::automatic);
    video_request.progress = [&progress](long done, long) { progress.update(done); };
    pipeline::render_video(performance, *avatar_model, *on_avatar, video_request, output);
    progress.finish();
  }
}

void list_and_exit(const Options& o) {
  if (o.list_languages) {
    for (const auto& language : speech::tts_languages()) std::cout << language << "\n";
  }
  if (o.list_voices) {
    std::cout << "espeak variants (--voice):";
    for (const auto& v : speech::espeak_voice_variants()) std::cout << " " << v;
    std::cout << "\nflite voices (--engine flite --voice): kal slt\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  // A file size limit (ulimit -f) then fails the write like a full disk, which orate reports and
  // cleans up after, instead of killing the process with a partial file left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  log::set_level(log::Level::warn);
  CLI::App app{"orate: text and speech to full-body avatar animation"};
  app.set_version_flag("--version", std::string("orate ") + ORATE_VERSION);
  app.require_subcommand(1);
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "log progress");
  app.add_flag("-q,--quiet", quiet, "print errors only");
  Options o;

  auto* tts = app.add_subcommand("tts", "speak text to a WAV file, with phoneme timings");
  add_text_options(*tts, o.text, false);
  add_markup_option(*tts, o);
  add_voice_options(*tts, o);
  tts->add_option("-o,--output", o.outputs, "speech.wav (and/or timeline .json)");
  tts->add_option("--timeline", o.timeline, "also write the phoneme/word timeline JSON here");
  tts->add_flag("--list-languages", o.list_languages, "list the languages and exit");
  tts->add_flag("--list-voices", o.list_voices, "list the voice variants and exit");

  auto* align = app.add_subcommand("align", "align speech with its transcript");
  align->add_option("--audio", o.audio, "speech: WAV, FLAC, OGG or MP3")->required();
  add_text_options(*align, o.text, true);
  add_markup_option(*align, o);
  align->add_option("--lang", o.language,
                    "language of the speech (espeak code); default: "
                    "detected from the transcript");
  add_align_options(*align, o);
  align->add_option("-o,--output", o.outputs, "alignment.json")->required();

  auto* analyze = app.add_subcommand(
      "analyze", "timeline of text and/or speech: phonemes, words, phrases, semantic tags, "
                 "intentions, audio features");
  add_text_options(*analyze, o.text, false);
  add_markup_option(*analyze, o);
  analyze->add_option("--audio", o.audio, "speech: WAV, FLAC, OGG or MP3 (else synthesised)");
  add_voice_options(*analyze, o);
  add_align_options(*analyze, o);
  analyze->add_option("--fps", o.fps, "feature frames per second (0, 1000]")->capture_default_str();
  analyze->add_flag("--spectral", o.spectral, "include per-frame log-mel and MFCC in the JSON");
  analyze->add_option("-o,--output", o.outputs, "timeline.json and/or speech.wav")->required();

  auto* animate = app.add_subcommand(
      "animate", "animate text and/or speech: ARKit-52 face (Live Link CSV), performance JSON");
  add_text_options(*animate, o.text, false);
  add_animation_options(*animate, o,
                        "face.csv (Live Link Face), body.bvh, performance.json, speech.wav, and "
                        "with --avatar: avatar.glb, video.mp4, still.png; repeatable");

  auto* render_cmd = app.add_subcommand(
      "render", "render text and/or speech on an avatar to video (MP4 with the speech)");
  add_text_options(*render_cmd, o.text, false);
  add_animation_options(*render_cmd, o, kVideoOutputs);

  auto* say = app.add_subcommand("say", "speak TEXT on an avatar: text to speech to video");
  say->add_option("TEXT", o.text.text, "the words to say (inline markup: docs/markup.md)")
      ->required()
      ->each([&o](const std::string&) {
        o.text.given = true;
        o.text.name = "TEXT";
      });
  add_animation_options(*say, o, kVideoOutputs);

  auto* avatar = app.add_subcommand("avatar", "make and inspect avatars (glTF, GLB, VRM)");
  avatar->require_subcommand(1);
  std::string avatar_file, avatar_output;
  auto* avatar_info = avatar->add_subcommand(
      "info", "what an avatar has: meshes, skin, humanoid bones, morph targets, materials");
  avatar_info->add_option("FILE", avatar_file, "a .glb, .gltf or .vrm file")->required();
  auto* avatar_generate = avatar->add_subcommand(
      "generate", "write the built-in avatar (ARKit-52 face, humanoid skeleton) as a GLB");
  avatar_generate->add_option("-o,--output", avatar_output, "the .glb file to write")->required();
  render::SheetOptions sheet;
  std::string sheet_camera = "face";
  auto* avatar_sheet = avatar->add_subcommand(
      "sheet", "a contact sheet of the avatar's 52 ARKit blendshapes at weight 1, as PNG");
  avatar_sheet->add_option("FILE", avatar_file, "a .glb, .gltf or .vrm file; default: built-in");
  avatar_sheet->add_option("-o,--output", avatar_output, "the .png file to write")->required();
  avatar_sheet->add_option("--tile", sheet.tile, "tile size in pixels [64, 1024]")->capture_default_str();
  avatar_sheet->add_option("--columns", sheet.columns, "tiles a row [1, 53]")->capture_default_str();
  avatar_sheet->add_option("--camera", sheet_camera, "shot: face, upper or full")->capture_default_str();

  // orate motion-db build DIR -o DB | orate motion-db info DB (docs/motion-db.md)
  auto* motion_db = app.add_subcommand("motion-db", "build or inspect a motion database");
  motion_db->require_subcommand(1);
  std::string db_input, db_output, db_annotations, db_skeleton, bone_map_file;
  body::BuildOptions db_build;
  double db_sigma = 0.0;
  auto* db_build_cmd = motion_db->add_subcommand(
      "build", "motion database from every BVH under DIR (with NAME.json annotations)");
  db_build_cmd->add_option("DIR", db_input, "folder of .bvh files (searched recursively)")->required();
  db_build_cmd->add_option("-o,--output", db_output, "the database file to write")->required();
  db_build_cmd->add_option("--annotations", db_annotations,
                           "annotation manifest (JSON keyed by file name); wins over sidecars");
  db_build_cmd->add_option("--skeleton", db_skeleton,
                           "file whose skeleton the database uses; default: the first file");
  db_build_cmd->add_option("--bone-map", bone_map_file,
                           "JSON {\"hips\": \"pelvis\", \"leftUpperArm\": \"upperarm_l\", ...}: "
                           "the joints of a rig the built-in tables do not know");
  db_build_cmd->add_option("--fps", db_build.frame_rate, "database frame rate (0, 240]")
      ->capture_default_str();
  db_build_cmd->add_option("--min-node", db_build.segmentation.min_node_seconds,
                           "shortest beat node, seconds [0.1, max]")->capture_default_str();
  db_build_cmd->add_option("--max-node", db_build.segmentation.max_node_seconds,
                           "longest beat node, seconds [min, 30]")->capture_default_str();
  db_build_cmd->add_option("--sigma", db_sigma,
                           "edge threshold on the transition cost; default: a percentile of them");
  db_build_cmd->add_option("--sigma-percentile", db_build.graph.sigma_percentile,
                           "percentile of all transition costs used as sigma (0, 100]")
      ->capture_default_str();
  db_build_cmd->add_option("--min-edges", db_build.graph.min_edges_per_node,
                           "cheapest exits and entries kept per node even above sigma [0, 100]")
      ->capture_default_str();
  db_build_cmd->add_flag("--connect", db_build.graph.connect_components,
                         "keep every node, joining other components to the largest by their "
                         "cheapest edges (default: drop them)");
  auto* db_info_cmd = motion_db->add_subcommand("info", "what a motion database holds");
  db_info_cmd->add_option("DB", db_input, "a database written by orate motion-db build")->required();

  // orate gestures realise LIBRARY.json -o DIR (docs/gestures.md)
  auto* gestures = app.add_subcommand("gestures", "authored gestures (docs/gestures.md)");
  gestures->require_subcommand(1);
  std::string gesture_library, gesture_dir;
  body::TakeOptions gesture_takes;
  auto* gestures_realise = gestures->add_subcommand(
      "realise", "realise a gesture library as BVH takes with annotations for motion-db build");
  gestures_realise->add_option("LIBRARY", gesture_library, "gesture library (.json)")->required();
  gestures_realise->add_option("-o,--output", gesture_dir, "folder for the takes")->required();
  gestures_realise->add_option("--variants", gesture_takes.variants,
                               "takes per gesture, every second mirrored [1, 20]")
      ->capture_default_str();
  gestures_realise->add_option("--seed", gesture_takes.seed, "seed of the variation")
      ->check(kSeed)
      ->capture_default_str();
  gestures_realise->add_option("--fps", gesture_takes.fps, "frames per second (0, 240]")
      ->capture_default_str();

  // orate gestures sheet [LIBRARY] [--avatar A] [--camera upper] -o sheet.png
  std::string gesture_sheet_avatar, gesture_sheet_output, gesture_sheet_camera = "upper";
  render::RenderOptions gesture_sheet_tile;
  gesture_sheet_tile.width = 480;
  gesture_sheet_tile.height = 270;
  int gesture_sheet_columns = 6;
  auto* gestures_sheet = gestures->add_subcommand(
      "sheet", "each semantic kind's key frame on an avatar from the default camera, as PNG, and "
               "whether each gesture reads from it");
  gestures_sheet->add_option("LIBRARY", gesture_library,
                             "gesture library (.json); default: the built-in gestures");
  gestures_sheet->add_option("--avatar", gesture_sheet_avatar, "a .glb, .gltf or .vrm; default: built-in");
  gestures_sheet->add_option("-o,--output", gesture_sheet_output, "the .png file to write")->required();
  gestures_sheet->add_option("--camera", gesture_sheet_camera, "shot: upper or full")->capture_default_str();
  gestures_sheet->add_option("--width", gesture_sheet_tile.width, "tile width in pixels")->capture_default_str();
  gestures_sheet->add_option("--height", gesture_sheet_tile.height, "tile height in pixels")->capture_default_str();
  bool gesture_sheet_skin = false;
  gestures_sheet->add_flag("--skin", gesture_sheet_skin,
                           "also measure how far the forearms' and wrists' skin stretches through "
                           "every frame of every gesture (slower)");
  gestures_sheet->add_option("--columns", gesture_sheet_columns, "tiles a row [1, 24]")
      ->check(CLI::Range(1, 24))
      ->capture_default_str();

  // orate eval body MOTION.bvh --audio SPEECH [--performance perf.json] [--other other.bvh]
  // orate serve: the live server and browser viewer (docs/protocol.md, docs/web.md)
  server::ServerOptions serve_options;
#ifdef ORATE_WEB_DIR
  serve_options.web_root = ORATE_WEB_DIR;
#endif
  std::string serve_web;
  auto* serve = app.add_subcommand(
      "serve", "live: animate text and speech as they arrive, over a WebSocket, with a browser viewer");
  serve->add_option("--host", serve_options.host,
                    "address to listen on (127.0.0.1: this machine only; 0.0.0.0: every network)")
      ->capture_default_str();
  serve->add_option("--port", serve_options.port, "port [0, 65535]; 0: any free port")
      ->capture_default_str();
  serve->add_option("--web", serve_web, "the viewer's folder; default: the viewer built with orate");
  serve->add_option("--max-sessions", serve_options.max_sessions,
                    "sessions at once [1, 10000]")->capture_default_str();
  serve->add_option("--workers", serve_options.workers,
                    "threads making animation [1, 64]")->capture_default_str();

  auto* eval = app.add_subcommand("eval", "measure animation quality");
  eval->require_subcommand(1);
  std::string eval_motion, eval_performance, eval_other, eval_report;
  auto* eval_body = eval->add_subcommand(
      "body", "rhythm alignment, foot skating (+ roughness, semantic coverage, diversity) of "
              "body motion against its speech (docs/body-eval.md)");
  eval_body->add_option("MOTION", eval_motion, "the motion: a .bvh file (orate's or real mocap)")
      ->required();
  eval_body->add_option("--audio", o.audio, "the speech it was made for")->required();
  eval_body->add_option("--performance", eval_performance,
                        "the performance JSON orate animate wrote with it: adds transition "
                        "roughness and semantic coverage");
  eval_body->add_option("--other", eval_other,
                        "the same input animated with another seed (.bvh): adds diversity");
  eval_body->add_option("-o,--output", eval_report, "also write the figures as JSON");
  eval_body->add_option("--bone-map", bone_map_file,
                        "JSON {\"hips\": \"pelvis\", ...}: the motion's joints, for a rig the "
                        "built-in tables do not know");
  cli::add_face_commands(app, *eval);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string command = app.get_subcommands().empty()
                              ? "orate"
                              : "orate " + app.get_subcommands().front()->get_name();
    std::cerr << "orate: error: " << e.what() << " (see " << command << " --help)\n";
    return kExitUsage;
  }
  if (verbose) log::set_level(log::Level::info);
  if (quiet) log::set_level(log::Level::error);

  try {
    pipeline::JsonOptions json;
    json.spectral_features = o.spectral;
    if (cli::run_face_commands(quiet)) {
    } else if (tts->parsed()) {
      if (o.list_languages || o.list_voices) {
        list_and_exit(o);
        return 0;
      }
      if (!o.text.given) fail("tts: give the text with --text or --text-file");
      if (!o.timeline.empty()) o.outputs.push_back(o.timeline);
      check_outputs(o.outputs, {".wav", ".json"}, "tts");
      auto analysis = pipeline::analyze(make_request(o, false));
      write_outputs(o.outputs, analysis, json);
    } else if (align->parsed()) {
      check_outputs(o.outputs, {".json"}, "align");
      json.frame_features = false;
      auto analysis = pipeline::analyze(make_request(o, true));
      write_outputs(o.outputs, analysis, json);
    } else if (db_build_cmd->parsed()) {
      { AtomicOutput probe(db_output); }  // fails fast on a bad output folder
      if (!db_annotations.empty()) db_build.annotations = db_annotations;
      if (!db_skeleton.empty()) db_build.skeleton_source = db_skeleton;
      if (!bone_map_file.empty()) {
        db_build.bone_map = motion::read_bone_map(bone_map_file);
        db_build.bone_map_source = bone_map_file;
      }
      if (db_sigma != 0.0) db_build.graph.sigma = db_sigma;
      db_build.progress = [](const std::string& line) { log::info("motion-db build: {}", line); };
      const body::MotionDatabase db = body::build_motion_database(db_input, db_build);
      const double kept = db.total_node_seconds();
      if (db.report.seconds_dropped > kKeptMotionWarning * (kept + db.report.seconds_dropped))
        log::warn("motion-db build: {:.0f}% of the motion lies outside the largest strongly "
                  "connected component and was dropped; --connect keeps it",
                  100.0 * db.report.seconds_dropped / (kept + db.report.seconds_dropped));
      body::save_motion_database(db_output, db);
      if (!quiet) std::cout << body::describe_motion_database(db, db_output);
    } else if (gestures_realise->parsed()) {
      const body::GestureLibrary library = body::load_gesture_library(gesture_library);
      const auto takes = body::write_gesture_takes(library, gesture_dir, gesture_takes);
      if (!quiet)
        std::cout << fmt::format("{} gestures, {} takes in {}\n", library.gestures.size(),
                                 takes.size(), gesture_dir);
    } else if (gestures_sheet->parsed()) {
      check_outputs({gesture_sheet_output}, {".png"}, "gestures sheet");
      const auto shot = render::shot_named(gesture_sheet_camera);
      if (!shot || *shot == render::Shot::face)
        fail("gestures sheet: unknown camera '{}' (cameras: upper, full)", gesture_sheet_camera);
      gesture_sheet_tile.shot = *shot;
      render::check(gesture_sheet_tile);
      const body::GestureLibrary library = gesture_library.empty()
                                               ? pipeline::builtin_gesture_library()
                                               : body::load_gesture_library(gesture_library);
      const auto loaded = gesture_sheet_avatar.empty() ? pipeline::load_default_avatar()
                                                       : avatar::load_avatar(gesture_sheet_avatar);
      avatar::require_skinned(loaded);
      const double aspect = static_cast<double>(gesture_sheet_tile.width) / gesture_sheet_tile.height;
      const auto readings = pipeline::read_gestures(loaded, library, *shot, aspect, true);
      pipeline::render_gesture_sheet(loaded, library, gesture_sheet_tile, gesture_sheet_columns,
                                     gesture_sheet_output);
      if (!quiet) {
        int reading = 0;
        for (const pipeline::GestureReading& g : readings) {
          const body::Readability& r = g.reading;
          reading += r.failures.empty() ? 1 : 0;
          std::cout << fmt::format(
              "{:<10} {:<24} forearm {:>3.0f} deg  finger {:>3.0f} deg  chest {:>5.2f}/{:>4.2f}  "
              "palm {:>5.2f}  out {:>4.1f}%  {}\n",
              text::to_string(g.kind), g.gesture + (g.brisk ? " (brisk)" : ""), r.forearm_angle,
              r.finger_angle, r.chest_height, r.chest_side, r.palm_facing, 100.0 * r.out_of_frame,
              r.failures.empty() ? "reads" : r.failures.front());
        }
        std::cout << fmt::format("{} of {} gestures read from the {} camera; sheet: {}\n", reading,
                                 readings.size(), gesture_sheet_camera, gesture_sheet_output);
      }
      if (gesture_sheet_skin && !quiet) {
        const auto stretched = pipeline::gesture_skin_stretch(loaded, library, true);
        int over = 0;
        for (const pipeline::GestureStretch& g : stretched) over += g.worst.ratio > 1.5f ? 1 : 0;
        for (std::size_t i = 0; i < stretched.size() && i < 5; ++i)
          std::cout << fmt::format("skin stretch {:5.2f}  {}{} at {:.2f} s\n", stretched[i].worst.ratio,
                                   stretched[i].gesture, stretched[i].brisk ? " (brisk)" : "",
                                   stretched[i].time);
        std::cout << fmt::format("arm skin: {} of {} takes stretch a triangle past 1.5 times its "
                                 "rest edge\n", over, stretched.size());
      }
    } else if (db_info_cmd->parsed()) {
      std::cout << body::describe_motion_database(body::load_motion_database(db_input), db_input);
    } else if (serve->parsed()) {
      if (const char* env = std::getenv("ORATE_WEB_DIR"); env && *env) serve_options.web_root = env;
      if (!serve_web.empty()) serve_options.web_root = serve_web;
      if (!serve_options.web_root.empty() &&
          !std::filesystem::is_regular_file(serve_options.web_root / "index.html"))
        fail("serve: no viewer in '{}' (index.html is missing; see docs/web.md)",
             serve_options.web_root.string());
      server::Server live(serve_options);
      // Scripts wait for this line (with --port 0 it is the only way to learn the port).
      std::cout << fmt::format("orate serve: listening on http://{}:{}/", serve_options.host,
                               live.port())
                << std::endl;
      live.run(true);
    } else if (avatar_generate->parsed()) {
      check_outputs({avatar_output}, {".glb"}, "avatar generate");
      avatar::write_default_avatar(avatar_output);
    } else if (avatar_sheet->parsed()) {
      check_outputs({avatar_output}, {".png"}, "avatar sheet");
      const auto shot = render::shot_named(sheet_camera);
      if (!shot) fail("avatar sheet: unknown camera '{}' (cameras: face, upper, full)", sheet_camera);
      sheet.shot = *shot;
      const auto loaded = avatar_file.empty() ? pipeline::load_default_avatar()
                                              : avatar::load_avatar(avatar_file);
      avatar::require_skinned(loaded);
      avatar::require_humanoid(loaded);
      const auto context = render::GlContext::create();
      const render::Image image = render::blendshape_sheet(loaded, sheet);
      render::write_png(avatar_output, image.width, image.height, image.rgba, false);
    } else if (avatar_info->parsed()) {
      auto loaded = avatar::load_avatar(avatar_file);
      std::cout << avatar::format_report(loaded, avatar::describe(loaded));
    } else if (animate->parsed() || render_cmd->parsed() || say->parsed()) {
      run_animation(o, animate->parsed() ? "animate" : render_cmd->parsed() ? "render" : "say",
                    quiet);
    } else if (eval_body->parsed()) {
      if (!eval_report.empty()) check_outputs({eval_report}, {".json"}, "eval body");
      pipeline::BodyEvalInput input;
      input.motion = motion::read_bvh(eval_motion);
      input.motion_source = eval_motion;
      if (!bone_map_file.empty()) {
        input.bone_map = motion::read_bone_map(bone_map_file);
        input.bone_map_source = bone_map_file;
      }
      const auto speech = audio::load_audio(o.audio);
      audio::FeatureOptions features;
      features.fps = o.fps;
      input.speech = pipeline::speech_rhythm(audio::extract_features(speech, features),
                                             speech.duration());
      if (!eval_performance.empty()) {
        const auto text = read_text_file(eval_performance, kMaxPerformanceBytes);
        const auto performance = nlohmann::json::parse(text, nullptr, false);
        if (performance.is_discarded()) fail("{}: not valid JSON", eval_performance);
        input.plan = pipeline::read_body_plan(performance, eval_performance);
      }
      if (!eval_other.empty()) input.other = motion::read_bvh(eval_other);
      const auto report = pipeline::evaluate_body(input);
      if (!quiet) std::cout << pipeline::format_report(report);
      if (!eval_report.empty())
        write_text_file(eval_report, pipeline::to_json(report).dump(2) + "\n");
    } else if (analyze->parsed()) {
      check_outputs(o.outputs, {".json", ".wav"}, "analyze");
      if (!o.text.given && o.audio.empty()) fail("analyze: give --text, --text-file or --audio");
      auto analysis = pipeline::analyze(make_request(o, true));
      write_outputs(o.outputs, analysis, json);
    }
  } catch (const orate::Error& e) {
    std::cerr << "orate: error: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "orate: internal error: " << e.what() << "\n";
    return kExitFailure;
  }
  return 0;
}
