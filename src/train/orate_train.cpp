// orate-train: the offline half of `orate train face` and `orate train upper-face` (the runtime
// `orate` runs this binary so it never links libtorch). docs/training.md has the options and the
// recipes of the committed models.
//
//   orate-train face --synthetic --facegood ../shared/data/face/facegood -o lips.olip
//   orate-train upper-face --holdout-group 008 --holdout-group 009 -o upper_face.oupf
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/log.hpp"
#include "orate/train/lip_training.hpp"
#include "orate/train/upper_face_training.hpp"

using namespace orate;

namespace {

std::string join(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : separator) + s;
  return out;
}

// Digits only: CLI11 would read "-5" into an unsigned seed as 2^64 - 5.
std::string check_seed(std::string& text) {
  const bool digits = !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
  return digits ? std::string() : "'" + text + "' is not a whole number 0 or more";
}

// The options of both trainers (fields both option structs have).
template <typename Options>
void add_training_options(CLI::App& cmd, Options& o) {
  cmd.add_option("--seed", o.seed, "random seed")->check(CLI::Validator(check_seed, "UINT"))->capture_default_str();
  cmd.add_option("--steps", o.max_steps, "most training steps [1, 10^7]")->capture_default_str();
  cmd.add_option("--minutes", o.max_minutes, "wall-clock budget (0, 600]")->capture_default_str();
  cmd.add_option("--batch", o.batch_size, "windows per step [1, 4096]")->capture_default_str();
  cmd.add_option("--learning-rate", o.learning_rate, "Adam learning rate")->capture_default_str();
  cmd.add_option("--input-noise", o.input_noise, "noise on the normalised audio features [0, 10]")
      ->capture_default_str();
  cmd.add_option("--dropout", o.dropout, "dropout on the blocks' residual branches [0, 0.9]")
      ->capture_default_str();
  cmd.add_option("--eval-every", o.eval_every, "steps between validation passes")
      ->capture_default_str();
  cmd.add_option("--patience", o.patience, "validation passes without improvement before stopping")
      ->capture_default_str();
  cmd.add_option("--threads", o.threads, "torch threads [1, 256]")->capture_default_str();
}

// Writes the --report JSON (when asked) and prints the summary line.
template <typename Recording>
void finish(const std::string& output, const std::string& description,
            const train::TrainReport& report, const std::vector<Recording>& training,
            const std::vector<Recording>& validation, const nlohmann::ordered_json& extra,
            const std::string& report_file) {
  nlohmann::ordered_json json;
  json["output"] = output;
  json["description"] = description;
  json["steps"] = report.steps;
  json["best_step"] = report.best_step;
  json["best_validation_loss"] = report.best_validation_loss;
  json["stopped_early"] = report.stopped_early;
  json["seconds"] = report.seconds;
  for (auto it = extra.begin(); it != extra.end(); ++it) json[it.key()] = it.value();
  auto& train_names = json["train"] = nlohmann::ordered_json::array();
  for (const auto& r : training) train_names.push_back(r.name);
  auto& validation_names = json["validation"] = nlohmann::ordered_json::array();
  for (const auto& r : validation) validation_names.push_back(r.name);
  if (!report_file.empty()) write_text_file(report_file, json.dump(2) + "\n");
  std::cout << fmt::format("{}: {} steps (best {}), validation loss {:.4f}, {:.0f} s\n", output,
                           report.steps, report.best_step, report.best_validation_loss,
                           report.seconds);
}

struct UpperFaceArgs {
  std::string output, report_file;
  std::vector<std::string> validation_groups, holdout_groups, livelink;
  std::vector<std::uint64_t> seeds = {1, 2, 3};
  bool no_synthetic = false;
  int synthetic_sentences = 0;
  double validation_fraction = 0.2;
  bool verbose = false;
  train::UpperFaceTrainOptions options;
};

void add_upper_face_command(CLI::App& app, UpperFaceArgs& a) {
  auto* cmd = app.add_subcommand(
      "upper-face",
      "train the learned upper face: the synthetic corpus with the prosody model's targets "
      "and/or Live Link Face captures (docs/training.md)");
  cmd->add_option("--livelink", a.livelink,
                  "a folder of Live Link Face NAME.csv + NAME.wav captures with upper-face "
                  "channels (repeatable)");
  cmd->add_flag("--no-synthetic", a.no_synthetic,
                "leave the synthetic corpus out (train on --livelink captures alone)");
  cmd->add_option("--synthetic-sentences", a.synthetic_sentences,
                  "use only the first N sentences of the corpus (0 = all 100)")
      ->check(CLI::Range(0, 100));
  cmd->add_option("--prosody-seeds", a.seeds,
                  "seeds of the prosody model's targets: one recording per utterance and seed")
      ->capture_default_str();
  cmd->add_option("--holdout-group", a.holdout_groups,
                  "leave this sentence group (e.g. 009) or capture (livelink/NAME) out entirely "
                  "(repeatable)");
  cmd->add_option("--validation-group", a.validation_groups,
                  "validate on this sentence group or capture (repeatable)");
  cmd->add_option("--validation-fraction", a.validation_fraction,
                  "share of sentence groups for validation when --validation-group is not given "
                  "[0, 1)")
      ->capture_default_str();
  auto& o = a.options;
  add_training_options(*cmd, o);
  cmd->add_option("--rollout", o.rollout_frames, "frames predicted per window [1, 10000]")
      ->capture_default_str();
  cmd->add_option("--l2-weight", o.l2_weight, "weight of the L2 term beside 1 - SSIM [0, 100]")
      ->capture_default_str();
  cmd->add_option("--sampling", o.sampling,
                  "largest share of histories holding the model's own predictions [0, 1]")
      ->capture_default_str();
  cmd->add_option("--report", a.report_file, "also write the training report as JSON");
  cmd->add_flag("-v,--verbose", a.verbose, "log every validation pass");
  cmd->add_option("-o,--output", a.output, "the weights file (.oupf)")->required();
}

void run_upper_face(UpperFaceArgs& a) {
  if (a.verbose) log::set_level(log::Level::info);
  a.options.verbose = a.verbose;
  AtomicOutput probe(a.output);
  auto config = train::default_upper_face_config();
  train::UpperFaceCorpusOptions corpus_options;
  corpus_options.synthetic.sentences = a.synthetic_sentences;
  corpus_options.seeds = a.seeds;
  std::vector<train::UpperFaceRecording> corpus;
  std::vector<std::string> sources;
  if (!a.no_synthetic) {
    corpus = train::upper_face_corpus(config, corpus_options);
    std::vector<std::string> seeds;
    for (auto seed : a.seeds) seeds.push_back(std::to_string(seed));
    sources.push_back(fmt::format(
        "the synthetic corpus ({} sentences, espeak-ng) with targets from the prosody upper face "
        "(seeds {})",
        a.synthetic_sentences ? a.synthetic_sentences : 100, join(seeds, ", ")));
  }
  for (const auto& dir : a.livelink) {
    for (auto& r : train::read_upper_face_livelink(dir, config)) corpus.push_back(std::move(r));
    sources.push_back("Live Link Face captures in " + dir);
  }
  if (corpus.empty()) fail("train upper-face: no training data (--no-synthetic and no --livelink)");
  for (const auto& g : a.holdout_groups) {
    auto before = corpus.size();
    std::erase_if(corpus, [&](const train::UpperFaceRecording& r) { return r.group == g; });
    if (corpus.size() == before)
      fail("train upper-face: --holdout-group '{}' is not among the groups", g);
  }
  auto split = train::split_upper_face_corpus(std::move(corpus), a.validation_groups,
                                              a.validation_fraction, a.options.seed);
  log::info("train upper-face: {} training and {} validation recordings", split.train.size(),
            split.validation.size());
  train::TrainReport report;
  auto weights =
      train::train_upper_face_model(split.train, split.validation, config, a.options, &report);
  std::vector<std::string> validation_groups;
  for (const auto& r : split.validation)
    if (std::find(validation_groups.begin(), validation_groups.end(), r.group) ==
        validation_groups.end())
      validation_groups.push_back(r.group);
  weights.config.description = fmt::format(
      "trained by orate train upper-face on {}{}; validation groups {}; {} training / {} "
      "validation recordings; seed {}, best of {} steps at step {}",
      join(sources, "; "),
      a.holdout_groups.empty() ? "" : ", without groups " + join(a.holdout_groups, ", "),
      join(validation_groups, ", "), split.train.size(), split.validation.size(), a.options.seed,
      report.steps, report.best_step);
  face::write_upper_face_model(a.output, weights);
  nlohmann::ordered_json extra;
  extra["holdout_groups"] = a.holdout_groups;
  extra["validation_groups"] = validation_groups;
  finish(a.output, weights.config.description, report, split.train, split.validation, extra,
         a.report_file);
}

}  // namespace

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
  add_training_options(*face_cmd, options);
  face_cmd->add_option("--window", options.window_frames, "training window in frames [8, 10000]")
      ->capture_default_str();
  face_cmd
      ->add_option("--motion-weight", options.motion_weight, "weight of the velocity term [0, 100]")
      ->capture_default_str();
  face_cmd
      ->add_option("--correlation-weight", options.correlation_weight,
                   "weight of the per-channel correlation term [0, 100]")
      ->capture_default_str();
  std::vector<double> speeds = {0.9, 1.1};
  bool no_speed_perturb = false;
  face_cmd
      ->add_option("--speed-perturb", speeds,
                   "speed factors of the extra training copies of each FACEGOOD or Live Link "
                   "recording, each in [0.5, 2] (comma-separated)")
      ->delimiter(',')
      ->capture_default_str();
  face_cmd->add_flag("--no-speed-perturb", no_speed_perturb,
                     "train on the captured recordings at their own speed only");
  face_cmd->add_option("--report", report_file, "also write the training report as JSON");
  face_cmd->add_flag("-v,--verbose", verbose, "log every validation pass");
  face_cmd->add_option("-o,--output", output, "the weights file (.olip)")->required();
  UpperFaceArgs upper;
  add_upper_face_command(app, upper);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, as orate's own: what is wrong and where the options are.
    const auto commands = app.get_subcommands();
    std::cerr << "orate-train: error: " << e.what() << " (see orate train "
              << (commands.empty() ? "face" : commands.front()->get_name()) << " --help)\n";
    return 2;
  }
  try {
    if (!face_cmd->parsed()) {
      run_upper_face(upper);
      return 0;
    }
    if (verbose) log::set_level(log::Level::info);
    options.verbose = verbose;
    AtomicOutput probe(output);
    auto config = train::default_lip_config();
    if (no_speed_perturb) speeds.clear();
    std::string perturbed;
    for (double f : speeds)
      perturbed += fmt::format("{}{:.2f}x", perturbed.empty() ? " (with copies at " : ", ", f);
    if (!perturbed.empty()) perturbed += " speed)";
    std::vector<train::Recording> recordings;
    auto add = [&recordings](std::vector<train::Recording> more) {
      for (auto& r : more) recordings.push_back(std::move(r));
    };
    std::vector<std::string> sources;
    if (!facegood.empty()) {
      add(train::read_facegood(facegood, config, speeds));
      sources.push_back("FACEGOOD pairs in " + facegood + perturbed);
    }
    for (const auto& dir : livelink) {
      add(train::read_livelink_folder(dir, config, speeds));
      sources.push_back("Live Link Face recordings in " + dir + perturbed);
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
      // The recording and its speed-perturbed copies.
      auto removed = std::erase_if(recordings, [&](const train::Recording& r) {
        return r.name == h || r.source == h;
      });
      if (removed == 0) fail("train face: --holdout '{}' is not among the recordings", h);
    }
    auto split = train::split_by_recording(std::move(recordings), validation, validation_fraction,
                                           options.seed);
    log::info("train face: {} training and {} validation recordings", split.train.size(),
              split.validation.size());
    train::TrainReport report;
    auto weights = train::train_lip_model(split.train, split.validation, config, options, &report);
    const auto held = join(holdout, ", ");
    weights.config.description = fmt::format(
        "trained by orate train face on {}{}; {} training / {} validation recordings; seed {}, "
        "best of {} steps at step {}",
        join(sources, "; "), held.empty() ? "" : " without " + held, split.train.size(),
        split.validation.size(), options.seed, report.steps, report.best_step);
    face::write_lip_model(output, weights);
    finish(output, weights.config.description, report, split.train, split.validation,
           nlohmann::ordered_json::object(), report_file);
  } catch (const std::exception& e) {
    std::cerr << "orate-train: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
