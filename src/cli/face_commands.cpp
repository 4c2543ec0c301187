#include "face_commands.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/strings.hpp"
#include "orate/face/lip_metrics.hpp"
#include "orate/face/livelink_csv.hpp"
#include "orate/face/track_comparison.hpp"

namespace fs = std::filesystem;

namespace orate::cli {

namespace {

constexpr std::size_t kMaxJsonBytes = 512u * 1024 * 1024;

struct State {
  CLI::App* train_face = nullptr;
  CLI::App* train_upper_face = nullptr;
  CLI::App* eval_face = nullptr;
  std::string pred, truth, alignment, report, channels = "mouth";
  double max_lag = 0.5;
  bool keep_times = false;
  std::string lip_model = "auto", lip_weights;
  std::optional<face::LipModel> loaded;
  std::string upper_face_model;
  std::optional<face::LearnedUpperFace> loaded_upper;
};

State& state() {
  static State s;
  return s;
}

// A performance JSON's "face" object (orate animate) or a bare {fps, channels, frames} object.
face::FaceTrack read_json_track(const std::string& file) {
  auto json = nlohmann::json::parse(read_text_file(file, kMaxJsonBytes), nullptr, false);
  if (json.is_discarded()) fail("{}: not valid JSON", file);
  const auto& f = json.contains("face") ? json["face"] : json;
  if (!f.is_object() || !f.contains("fps") || !f.contains("channels") || !f.contains("frames"))
    fail("{}: no face track (need \"face\": {{\"fps\", \"channels\", \"frames\"}})", file);
  if (!f["fps"].is_number() || !(f["fps"].get<double>() > 0.0))
    fail("{}: face.fps must be a positive number", file);
  std::vector<face::BlendShape> columns;
  for (const auto& name : f["channels"]) {
    auto shape = name.is_string() ? face::find_blend_shape(name.get<std::string>()) : std::nullopt;
    if (!shape) fail("{}: face.channels: '{}' is not an ARKit blend shape", file, name.dump());
    columns.push_back(*shape);
  }
  const auto& frames = f["frames"];
  if (!frames.is_array()) fail("{}: face.frames must be an array", file);
  auto track = face::FaceTrack::neutral(f["fps"].get<double>(), static_cast<int>(frames.size()),
                                        false, f.value("start_time", 0.0));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].is_array() || frames[i].size() != columns.size())
      fail("{}: face.frames[{}] has {} values (channels lists {})", file, i, frames[i].size(),
           columns.size());
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (!frames[i][k].is_number()) fail("{}: face.frames[{}][{}] is not a number", file, i, k);
      track.set(static_cast<int>(i), columns[k], std::clamp(frames[i][k].get<float>(), 0.0f, 1.0f));
    }
  }
  return track;
}

face::FaceTrack read_track(const std::string& file) {
  auto ext = ascii_lower(fs::path(file).extension().string());
  if (ext == ".csv") return face::read_livelink_csv(file);
  if (ext == ".json") return read_json_track(file);
  fail("{}: unsupported face track format '{}' (.csv Live Link Face or .json performance)", file,
       ext);
}

// Phonemes of an `orate align` / `orate analyze` JSON.
speech::SpeechTrack read_alignment(const std::string& file) {
  auto json = nlohmann::json::parse(read_text_file(file, kMaxJsonBytes), nullptr, false);
  if (json.is_discarded()) fail("{}: not valid JSON", file);
  if (!json.contains("phonemes") || !json["phonemes"].is_array())
    fail("{}: no \"phonemes\" array (write it with orate align or orate analyze)", file);
  speech::SpeechTrack speech;
  std::size_t i = 0;
  for (const auto& p : json["phonemes"]) {
    if (!p.is_object() || !p.contains("symbol") || !p["symbol"].is_string() ||
        !p.contains("start") || !p["start"].is_number() || !p.contains("end") ||
        !p["end"].is_number())
      fail("{}: phonemes[{}] needs \"symbol\", \"start\" and \"end\"", file, i);
    speech::Phoneme phoneme;
    phoneme.symbol = p["symbol"].get<std::string>();
    speech.phonemes.push_back({phoneme, p["start"].get<double>(), p["end"].get<double>()});
    if (speech.phonemes.back().end < speech.phonemes.back().start)
      fail("{}: phonemes[{}] ends before it starts", file, i);
    ++i;
  }
  return speech;
}

std::vector<face::BlendShape> channels_named(const std::string& spec) {
  if (spec == "mouth") return face::active_mouth_channels();
  if (spec == "lips") return face::lip_model_default_outputs();
  std::vector<face::BlendShape> out;
  std::string name;
  for (std::size_t i = 0; i <= spec.size(); ++i) {
    if (i == spec.size() || spec[i] == ',') {
      auto shape = face::find_blend_shape(name);
      if (!shape)
        fail("--channels: '{}' is not an ARKit blend shape (or give mouth or lips)", name);
      out.push_back(*shape);
      name.clear();
    } else {
      name += spec[i];
    }
  }
  return out;
}

void run_eval_face(bool quiet) {
  auto& s = state();
  if (!(s.max_lag >= 0.0 && s.max_lag <= 5.0)) fail("--max-lag {} out of [0, 5]", s.max_lag);
  if (!s.report.empty()) AtomicOutput probe(s.report);
  auto channels = channels_named(s.channels);
  auto pred = read_track(s.pred), truth = read_track(s.truth);
  if (!s.keep_times) pred.start_time = truth.start_time = 0.0;
  face::ComparisonOptions options;
  options.max_lag_seconds = s.max_lag;
  auto comparison = face::compare_face_tracks(pred, truth, channels, options);
  nlohmann::ordered_json json;
  json["frames"] = comparison.frames;
  json["mean_pearson_r"] = comparison.mean_r;
  json["mean_mse"] = comparison.mean_mse;
  json["lag_ms"] = 1000.0 * comparison.lag_seconds;
  auto& per_channel = json["channels"] = nlohmann::ordered_json::object();
  std::string text = "| channel | Pearson r | MSE |\n|---|---|---|\n";
  for (const auto& c : comparison.channels) {
    per_channel[std::string(face::name(c.shape))] = {{"pearson_r", c.pearson_r}, {"mse", c.mse}};
    text += fmt::format("| {} | {:.3f} | {:.5f} |\n", face::name(c.shape), c.pearson_r, c.mse);
  }
  text += fmt::format(
      "| **mean** | {:.3f} | {:.5f} |\n\n{} frames; lag maximising the "
      "cross-correlation: {:.0f} ms (positive: the prediction is late)\n",
      comparison.mean_r, comparison.mean_mse, comparison.frames, 1000.0 * comparison.lag_seconds);
  if (!s.alignment.empty()) {
    auto speech = read_alignment(s.alignment);
    for (const auto* which : {"pred", "truth"}) {
      const auto& track = std::string(which) == "pred" ? pred : truth;
      auto closure = face::bilabial_closure(track, speech);
      json[std::string("bilabial_closure_") + which] = {
          {"closed", closure.closed}, {"total", closure.total}, {"rate", closure.rate()}};
      text += fmt::format("bilabial closure ({}): {}/{} ({:.1f}%)\n", which, closure.closed,
                          closure.total, 100.0 * closure.rate());
    }
  }
  if (!quiet) std::cout << text;
  if (!s.report.empty()) write_text_file(s.report, json.dump(2) + "\n");
}

// Runs `orate-train COMMAND ARGS` in place of this process.
[[noreturn]] void run_trainer(const std::string& command, const CLI::App& parsed) {
  auto self = fs::read_symlink("/proc/self/exe");
  auto trainer = self.parent_path() / "orate-train";
  if (!fs::exists(trainer))
    fail(
        "train {}: {} is not there (the trainer is built only with libtorch: apt-get install "
        "libtorch-dev libopenblas0-pthread, then rebuild; docs/training.md)",
        command, trainer.string());
  // OpenBLAS threads fight torch's on few cores (docs/dependencies.md); it reads this at load time.
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  std::vector<std::string> args = {trainer.string(), command};
  for (const auto& a : parsed.remaining()) args.push_back(a);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(trainer.c_str(), argv.data());
  fail("train {}: cannot run {}: {}", command, trainer.string(), std::strerror(errno));
}

}  // namespace

void add_face_commands(CLI::App& app, CLI::App& eval) {
  auto& s = state();
  auto* train = app.add_subcommand("train", "train orate's networks on your data (needs libtorch)");
  train->require_subcommand(1);
  s.train_face = train->add_subcommand(
      "face",
      "train the learned lip model; `orate train face --help` lists its options "
      "(docs/training.md)");
  s.train_face->prefix_command();
  s.train_face->set_help_flag();
  s.train_upper_face = train->add_subcommand(
      "upper-face",
      "train the learned upper face; `orate train upper-face --help` lists its options "
      "(docs/training.md)");
  s.train_upper_face->prefix_command();
  s.train_upper_face->set_help_flag();
  s.eval_face = eval.add_subcommand(
      "face",
      "compare a face track with a reference: per-channel Pearson r and MSE, lag, and "
      "with an alignment the bilabial closure rate (docs/face.md)");
  s.eval_face->add_option("--pred", s.pred, "the prediction: Live Link .csv or performance .json")
      ->required();
  s.eval_face->add_option("--truth", s.truth, "the reference: Live Link .csv or performance .json")
      ->required();
  s.eval_face->add_option("--alignment", s.alignment,
                          "phoneme timeline JSON (orate align/analyze): adds bilabial closure");
  s.eval_face
      ->add_option("--channels", s.channels,
                   "mouth (the 14 active mouth channels), lips (jaw + mouth), or a "
                   "comma-separated list of ARKit names")
      ->capture_default_str();
  s.eval_face->add_option("--max-lag", s.max_lag, "largest lag searched, seconds [0, 5]")
      ->capture_default_str();
  s.eval_face->add_flag("--keep-times", s.keep_times,
                        "compare on the tracks' own clocks (default: both start at 0)");
  s.eval_face->add_option("-o,--output", s.report, "also write the figures as JSON");
}

void add_lip_model_options(CLI::App& command) {
  auto& s = state();
  command
      .add_option("--lip-model", s.lip_model,
                  "coarticulation, learned, or auto (learned when weights are available)")
      ->check(CLI::IsMember({"coarticulation", "learned", "auto"}))
      ->capture_default_str();
  command.add_option("--lip-weights", s.lip_weights,
                     "learned lip model weights (.olip; default: assets/models/lips.olip)");
  command.add_option("--upper-face-model", s.upper_face_model,
                     "learned upper-face weights (.oupf, orate train upper-face) instead of the "
                     "prosody upper face");
}

void apply_lip_model_options(pipeline::AnimateRequest& request) {
  auto& s = state();
  request.lip_model = s.lip_model == "coarticulation" ? pipeline::LipModelChoice::coarticulation
                      : s.lip_model == "learned"      ? pipeline::LipModelChoice::learned
                                                      : pipeline::LipModelChoice::automatic;
  if (!s.lip_weights.empty()) {
    if (!s.loaded) s.loaded.emplace(face::LipModel::load(s.lip_weights));
    request.learned_lips = &*s.loaded;
  }
  if (!s.upper_face_model.empty()) {
    if (!s.loaded_upper) s.loaded_upper.emplace(face::LearnedUpperFace::load(s.upper_face_model));
    request.face.upper_model = &*s.loaded_upper;
  }
}

bool run_face_commands(bool quiet) {
  auto& s = state();
  if (s.train_face && s.train_face->parsed()) run_trainer("face", *s.train_face);
  if (s.train_upper_face && s.train_upper_face->parsed())
    run_trainer("upper-face", *s.train_upper_face);
  if (s.eval_face && s.eval_face->parsed()) {
    run_eval_face(quiet);
    return true;
  }
  return false;
}

}  // namespace orate::cli
