// orate-train: the offline half of `orate train face` (the runtime `orate` runs this binary so it
// never links libtorch). docs/training.md has the options and the recipes of the committed models.
//
//   orate-train face --synthetic --facegood ../shared/data/face/facegood -o lips.olip
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/log.hpp"
#include "orate/train/lip_training.hpp"

using namespace orate;

int main(int argc, char** argv) {
  log::set_level(log::Level::warn);
  CLI::App app{"orate-train: train orate's networks (run as `orate train ...`)"};
  app.require_subcommand(1);
  auto* face_cmd = app.add_subcommand("face", "train the learned lip model (docs/training.md)");
  std::string facegood, output, report_file;
  std::vector<std::string> livelink, validation, holdout;
  bool synthetic = false, verbose = false;
  int synthetic_sentences = 0;
  double validation_fraction = 0.2;
  train::TrainOptions options;
  face_cmd->add_option("--facegood", facegood, "a FACEGOOD folder (bs_value/*.npy + wav/*.wav)");
  face_cmd->add_option("--livelink", livelink, "a folder of Live Link Face NAME.csv + NAME.wav");
  face_cmd->add_flag("--synthetic", synthetic,
                     "add the synthetic corpus (espeak-ng voices over the project's sentences, "
                     "targets from the coarticulation model)");
  face_cmd
      ->add_option("--synthetic-sentences", synthetic_sentences,
                   "use only the first N sentences of the corpus (0 = all 100)")
      ->check(CLI::Range(0, 100));
  face_cmd->add_option("--holdout", holdout,
                       "leave this recording out entirely (e.g. facegood/1114_2_05)");
  face_cmd->add_option("--validation", validation, "validate on this recording (repeatable)");
  face_cmd
      ->add_option("--validation-fraction", validation_fraction,
                   "share of recordings for validation when --validation is not given [0, 1)")
      ->capture_default_str();
  face_cmd->add_option("--seed", options.seed, "random seed")->capture_default_str();
  face_cmd->add_option("--steps", options.max_steps, "most training steps [1, 10^7]")
      ->capture_default_str();
  face_cmd->add_option("--minutes", options.max_minutes, "wall-clock budget (0, 600]")
      ->capture_default_str();
  face_cmd->add_option("--batch", options.batch_size, "windows per step [1, 4096]")
      ->capture_default_str();
  face_cmd->add_option("--window", options.window_frames, "training window in frames [8, 10000]")
      ->capture_default_str();
  face_cmd->add_option("--learning-rate", options.learning_rate, "Adam learning rate")
      ->capture_default_str();
  face_cmd
      ->add_option("--motion-weight", options.motion_weight, "weight of the velocity term [0, 100]")
      ->capture_default_str();
  face_cmd
      ->add_option("--input-noise", options.input_noise,
                   "noise on the normalised audio features [0, 10]")
      ->capture_default_str();
  face_cmd->add_option("--dropout", options.dropout, "dropout in the blocks [0, 0.9]")
      ->capture_default_str();
  face_cmd->add_option("--eval-every", options.eval_every, "steps between validation passes")
      ->capture_default_str();
  face_cmd
      ->add_option("--patience", options.patience,
                   "validation passes without improvement "
                   "before stopping")
      ->capture_default_str();
  face_cmd->add_option("--threads", options.threads, "torch threads [1, 256]")
      ->capture_default_str();
  face_cmd->add_option("--report", report_file, "also write the training report as JSON");
  face_cmd->add_flag("-v,--verbose", verbose, "log every validation pass");
  face_cmd->add_option("-o,--output", output, "the weights file (.olip)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (verbose) log::set_level(log::Level::info);
    options.verbose = verbose;
    AtomicOutput probe(output);
    auto config = train::default_lip_config();
    std::vector<train::Recording> recordings;
    auto add = [&recordings](std::vector<train::Recording> more) {
      for (auto& r : more) recordings.push_back(std::move(r));
    };
    std::vector<std::string> sources;
    if (!facegood.empty()) {
      add(train::read_facegood(facegood, config));
      sources.push_back("FACEGOOD pairs in " + facegood);
    }
    for (const auto& dir : livelink) {
      add(train::read_livelink_folder(dir, config));
      sources.push_back("Live Link Face recordings in " + dir);
    }
    if (synthetic) {
      train::SyntheticOptions synthetic_options;
      synthetic_options.sentences = synthetic_sentences;
      add(train::synthetic_corpus(config, synthetic_options));
      sources.push_back(fmt::format("the synthetic corpus ({} sentences)",
                                    synthetic_sentences ? synthetic_sentences : 100));
    }
    if (recordings.empty())
      fail("train face: no training data (give --facegood, --livelink or --synthetic)");
    for (const auto& h : holdout) {
      auto it = std::find_if(recordings.begin(), recordings.end(),
                             [&](const train::Recording& r) { return r.name == h; });
      if (it == recordings.end()) fail("train face: --holdout '{}' is not among the recordings", h);
      recordings.erase(it);
    }
    auto split = train::split_by_recording(std::move(recordings), validation, validation_fraction,
                                           options.seed);
    log::info("train face: {} training and {} validation recordings", split.train.size(),
              split.validation.size());
    train::TrainReport report;
    auto weights = train::train_lip_model(split.train, split.validation, config, options, &report);
    std::string joined;
    for (const auto& s : sources) joined += (joined.empty() ? "" : "; ") + s;
    std::string held;
    for (const auto& h : holdout) held += (held.empty() ? "" : ", ") + h;
    weights.config.description = fmt::format(
        "trained by orate train face on {}{}; {} training / {} validation recordings; seed {}, "
        "best of {} steps at step {}",
        joined, held.empty() ? "" : " without " + held, split.train.size(), split.validation.size(),
        options.seed, report.steps, report.best_step);
    face::write_lip_model(output, weights);
    nlohmann::ordered_json json;
    json["output"] = output;
    json["description"] = weights.config.description;
    json["steps"] = report.steps;
    json["best_step"] = report.best_step;
    json["best_validation_loss"] = report.best_validation_loss;
    json["stopped_early"] = report.stopped_early;
    json["seconds"] = report.seconds;
    auto& train_names = json["train"] = nlohmann::ordered_json::array();
    for (const auto& r : split.train) train_names.push_back(r.name);
    auto& validation_names = json["validation"] = nlohmann::ordered_json::array();
    for (const auto& r : split.validation) validation_names.push_back(r.name);
    if (!report_file.empty()) write_text_file(report_file, json.dump(2) + "\n");
    std::cout << fmt::format("{}: {} steps (best {}), validation loss {:.4f}, {:.0f} s\n", output,
                             report.steps, report.best_step, report.best_validation_loss,
                             report.seconds);
  } catch (const std::exception& e) {
    std::cerr << "orate-train: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
