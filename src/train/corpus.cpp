#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>

#include "orate/audio/features.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/log.hpp"
#include "orate/core/strings.hpp"
#include "orate/face/articulation.hpp"
#include "orate/face/coarticulation.hpp"
#include "orate/face/livelink_csv.hpp"
#include "orate/speech/tts.hpp"
#include "orate/train/lip_training.hpp"

namespace fs = std::filesystem;

namespace orate::train {

namespace {

constexpr std::size_t kMaxNpyBytes = 512u * 1024 * 1024;
constexpr double kFacegoodFps = 30.0;  // FACEGOOD's README: animation exported at 30 fps
// A recording whose loudest frame is below this has no speech to learn from.
constexpr double kSpeechFloorDb = -60.0;

std::string trim(std::string s) {
  auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

// The value of `key` in a .npy header dictionary: the text up to the next top-level comma.
std::string header_field(const std::string& header, const std::string& key,
                         const std::string& source) {
  auto at = header.find("'" + key + "'");
  if (at == std::string::npos) fail("{}: .npy header has no '{}'", source, key);
  auto colon = header.find(':', at);
  if (colon == std::string::npos) fail("{}: .npy header field '{}' has no value", source, key);
  std::size_t end = colon + 1;
  int depth = 0;
  for (; end < header.size(); ++end) {
    char c = header[end];
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if ((c == ',' || c == '}') && depth == 0) break;
  }
  return trim(header.substr(colon + 1, end - colon - 1));
}

// CSV fields with double quotes ("max(a,b)").
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      out.emplace_back();
    else if (c != '\r')
      out.back() += c;
  }
  return out;
}

// The phonemes of an `orate align` / `orate analyze` JSON, on the audio's clock.
speech::SpeechTrack read_alignment_phonemes(const fs::path& file) {
  auto json = nlohmann::json::parse(read_text_file(file, 64u << 20), nullptr, false);
  if (json.is_discarded()) fail("{}: not valid JSON", file.string());
  if (!json.contains("phonemes") || !json["phonemes"].is_array())
    fail("{}: no \"phonemes\" array (write it with orate align)", file.string());
  speech::SpeechTrack speech;
  for (std::size_t i = 0; i < json["phonemes"].size(); ++i) {
    const auto& p = json["phonemes"][i];
    if (!p.is_object() || !p.contains("symbol") || !p["symbol"].is_string() ||
        !p.contains("start") || !p["start"].is_number() || !p.contains("end") ||
        !p["end"].is_number() || p["end"].get<double>() < p["start"].get<double>())
      fail("{}: phonemes[{}] needs \"symbol\", \"start\" and \"end\" (end >= start)", file.string(),
           i);
    speech::Phoneme phoneme;
    phoneme.symbol = p["symbol"].get<std::string>();
    speech.phonemes.push_back({phoneme, p["start"].get<double>(), p["end"].get<double>()});
  }
  return speech;
}

}  // namespace

face::LipModelConfig default_lip_config() {
  face::LipModelConfig config;
  config.outputs = face::lip_model_default_outputs();
  return config;
}

NpyMatrix parse_npy(const std::string& bytes, const std::string& source) {
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0)
    fail("{}: not a NumPy .npy file (no \\x93NUMPY magic)", source);
  int major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, offset = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail("{}: truncated .npy header", source);
    for (int i = 0; i < 4; ++i)
      header_len |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    offset = 12;
  } else {
    fail("{}: .npy format version {} is not supported (1, 2 or 3)", source, major);
  }
  if (bytes.size() < offset + header_len) fail("{}: truncated .npy header", source);
  std::string header = bytes.substr(offset, header_len);
  auto descr = header_field(header, "descr", source);
  std::size_t item = 0;
  if (descr == "'<f8'")
    item = 8;
  else if (descr == "'<f4'")
    item = 4;
  else
    fail("{}: .npy dtype {} is not supported (need little-endian float64 '<f8' or float32 '<f4')",
         source, descr);
  if (header_field(header, "fortran_order", source) != "False")
    fail("{}: .npy array is in Fortran order (need C order)", source);
  auto shape_text = header_field(header, "shape", source);
  std::vector<std::size_t> shape;
  std::string number;
  for (char c : shape_text) {
    if (std::isdigit(static_cast<unsigned char>(c)))
      number += c;
    else if (c == ',' || c == ')') {
      if (!number.empty()) shape.push_back(std::stoull(number));
      number.clear();
    } else if (c != '(' && c != 'L' && c != ' ')
      fail("{}: .npy shape {} is malformed", source, shape_text);
  }
  if (shape.size() != 2)
    fail("{}: .npy array has shape {} (need 2-D: frames x channels)", source, shape_text);
  NpyMatrix m{shape[0], shape[1], {}};
  const std::size_t count = m.rows * m.cols, data_offset = offset + header_len;
  if (bytes.size() - data_offset != count * item)
    fail("{}: .npy data is {} bytes, shape {} needs {}", source, bytes.size() - data_offset,
         shape_text, count * item);
  m.data.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const char* p = bytes.data() + data_offset + i * item;
    if (item == 8)
      std::memcpy(&m.data[i], p, 8);
    else {
      float f;
      std::memcpy(&f, p, 4);
      m.data[i] = f;
    }
  }
  return m;
}

NpyMatrix read_npy(const fs::path& file) {
  return parse_npy(read_text_file(file, kMaxNpyBytes), file.string());
}

face::FaceTrack read_facegood_track(const fs::path& dir, const std::string& take) {
  auto names_file = dir / "doc_bsname.txt";
  std::istringstream names_in(read_text_file(names_file, 1 << 20));
  std::string line;
  std::getline(names_in, line);
  int declared = 0;
  auto first = trim(line);
  if (std::from_chars(first.data(), first.data() + first.size(), declared).ec != std::errc{})
    fail("{}: line 1: expected the column count, found '{}'", names_file.string(), first);
  std::vector<std::string> names;
  while (std::getline(names_in, line))
    if (auto n = trim(line); !n.empty()) names.push_back(n);
  if (static_cast<int>(names.size()) != declared)
    fail("{}: {} column names, the first line says {}", names_file.string(), names.size(),
         declared);
  // The shipped arrays are one column to the right of the list: column 0 is always 0, name i is
  // column i + 1 and the last name has no column. The data shows it: only so do the left and right
  // halves of symmetric shapes (lowerLipDepress, lipCornerPull, suck) hold identical curves, and
  // otherwise brow_raise_r would move with the lower lip in a mouth-only capture.
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i + 1 < names.size(); ++i) column.emplace(names[i], i + 1);

  auto mapping_file = dir / "arkit_mapping_from_xlsx.csv";
  std::istringstream mapping_in(read_text_file(mapping_file, 1 << 20));
  std::vector<std::pair<face::BlendShape, std::vector<std::size_t>>> mapping;
  int line_number = 0;
  while (std::getline(mapping_in, line)) {
    ++line_number;
    auto fields = csv_fields(line);
    if (fields.size() < 7 || ascii_lower(trim(fields[6])) != "valid") continue;
    auto shape = face::find_blend_shape(trim(fields[0]));
    if (!shape)
      fail("{}: line {}: '{}' is not an ARKit blend shape", mapping_file.string(), line_number,
           fields[0]);
    auto expression = trim(fields[2]);
    if (expression.starts_with("max(") && expression.ends_with(")"))
      expression = expression.substr(4, expression.size() - 5);
    std::vector<std::size_t> sources;
    std::stringstream parts(expression);
    std::string part;
    while (std::getline(parts, part, ',')) {
      auto it = column.find(trim(part));
      if (it == column.end())
        fail("{}: line {}: column '{}' is not in {}", mapping_file.string(), line_number,
             trim(part), names_file.string());
      sources.push_back(it->second);
    }
    mapping.emplace_back(*shape, std::move(sources));
  }
  if (mapping.empty()) fail("{}: no rows marked valid", mapping_file.string());

  auto npy_file = dir / "bs_value" / ("bs_value_" + take + ".npy");
  auto values = read_npy(npy_file);
  if (values.cols != names.size())
    fail("{}: {} columns, {} names {}", npy_file.string(), values.cols,
         names_file.filename().string(), names.size());
  auto track = face::FaceTrack::neutral(kFacegoodFps, static_cast<int>(values.rows));
  for (std::size_t i = 0; i < values.rows; ++i)
    for (const auto& [shape, sources] : mapping) {
      double v = 0.0;
      for (auto c : sources) v = std::max(v, values.data[i * values.cols + c]);
      if (!std::isfinite(v))
        fail("{}: row {}: a non-finite value for {}", npy_file.string(), i, face::name(shape));
      track.set(static_cast<int>(i), shape, static_cast<float>(std::clamp(v, 0.0, 1.0)));
    }
  return track;
}

Recording make_recording(std::string name, const audio::AudioBuffer& audio,
                         const face::FaceTrack& target, const speech::SpeechTrack* phonemes,
                         const face::LipModelConfig& config) {
  if (audio.samples.empty()) fail("{}: the audio is empty", name);
  auto features = audio::extract_features(audio, face::lip_feature_options(config));
  float loudest = 0.0f;
  for (float r : features.rms) loudest = std::max(loudest, r);
  if (20.0 * std::log10(std::max(loudest, 1e-10f)) < kSpeechFloorDb)
    fail("{}: no speech in the audio (every frame is below {} dBFS)", name, kSpeechFloorDb);
  Recording r;
  r.name = std::move(name);
  r.source = r.name;
  r.has_phonemes = phonemes != nullptr;
  r.inputs = face::make_lip_inputs(features, phonemes);
  // The target is sampled at the feature frames; frames past either end are dropped.
  int frames = std::min(features.frame_count,
                        static_cast<int>(std::floor(target.duration() * config.fps + 1e-6)));
  if (frames < 2) fail("{}: the face track and the audio overlap by less than two frames", r.name);
  const int dim = config.audio_dim();
  r.inputs.frame_count = frames;
  r.inputs.audio.resize(static_cast<std::size_t>(frames) * dim);
  r.inputs.phonemes.resize(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i)
    for (auto shape : config.outputs)
      r.targets.push_back(target.sample(shape, target.start_time + i / config.fps));
  return r;
}

SpeedCopy speed_perturb(const audio::AudioBuffer& audio, const face::FaceTrack& track,
                        const speech::SpeechTrack* phonemes, double factor) {
  if (!(factor >= 0.5 && factor <= 2.0))
    fail("speed perturbation: factor {} out of [0.5, 2]", factor);
  if (audio.sample_rate <= 0 || track.fps <= 0)
    fail("speed perturbation: the audio or the face track has no rate");
  SpeedCopy copy;
  // Read at a rate `factor` times the real one, then resampled back: faster and higher.
  auto relabelled = audio;
  relabelled.sample_rate = static_cast<int>(std::lround(audio.sample_rate * factor));
  copy.audio = audio::resample(relabelled, audio.sample_rate);
  const double scale = static_cast<double>(relabelled.sample_rate) / audio.sample_rate;
  const int frames = static_cast<int>(std::floor(track.frame_count / scale + 1e-9));
  copy.track = face::FaceTrack::neutral(track.fps, frames, track.has_rotations(),
                                        track.start_time / scale);
  for (int i = 0; i < frames; ++i) {
    const Seconds t = track.start_time + i * scale / track.fps;
    for (int c = 0; c < face::kBlendShapeCount; ++c) {
      auto shape = static_cast<face::BlendShape>(c);
      copy.track.set(i, shape, track.sample(shape, t));
    }
    if (track.has_rotations()) {
      // Rotations (head, eyes) are held at the nearest source frame.
      const int j = std::clamp(static_cast<int>(std::lround(i * scale)), 0, track.frame_count - 1);
      std::copy_n(track.rotations.begin() + static_cast<std::ptrdiff_t>(j) * face::kRotationCount,
                  face::kRotationCount,
                  copy.track.rotations.begin() + static_cast<std::ptrdiff_t>(i) * face::kRotationCount);
    }
  }
  if (phonemes) {
    copy.phonemes = *phonemes;
    copy.phonemes.audio = {};
    for (auto& p : copy.phonemes.phonemes) {
      p.start /= scale;
      p.end /= scale;
    }
    for (auto& w : copy.phonemes.words) {
      w.start /= scale;
      w.end /= scale;
    }
  }
  return copy;
}

namespace {

// A captured recording and its speed-perturbed copies.
void add_with_copies(std::vector<Recording>& out, const std::string& name,
                     const audio::AudioBuffer& audio, const face::FaceTrack& track,
                     const speech::SpeechTrack* phonemes, const face::LipModelConfig& config,
                     std::span<const double> speeds) {
  out.push_back(make_recording(name, audio, track, phonemes, config));
  for (double factor : speeds) {
    if (!(factor >= 0.5 && factor <= 2.0) || factor == 1.0)
      fail("speed perturbation: factor {} must be in [0.5, 2] and not 1", factor);
    auto copy = speed_perturb(audio, track, phonemes, factor);
    auto r = make_recording(fmt::format("{}@{:.2f}x", name, factor), copy.audio, copy.track,
                            phonemes ? &copy.phonemes : nullptr, config);
    r.source = name;
    out.push_back(std::move(r));
  }
}

}  // namespace

std::vector<Recording> read_facegood(const fs::path& dir, const face::LipModelConfig& config,
                                     std::span<const double> speeds) {
  if (!fs::is_directory(dir / "bs_value") || !fs::is_directory(dir / "wav"))
    fail("{}: not a FACEGOOD folder (needs bs_value/ and wav/)", dir.string());
  std::vector<std::string> takes;
  for (const auto& entry : fs::directory_iterator(dir / "bs_value")) {
    auto stem = entry.path().stem().string();
    if (entry.path().extension() == ".npy" && stem.starts_with("bs_value_"))
      takes.push_back(stem.substr(9));
  }
  std::sort(takes.begin(), takes.end());
  if (takes.empty()) fail("{}: no bs_value_*.npy files", (dir / "bs_value").string());
  std::vector<Recording> out;
  for (const auto& take : takes) {
    auto wav = dir / "wav" / (take + ".wav");
    if (!fs::exists(wav)) fail("{}: missing (the audio of bs_value_{}.npy)", wav.string(), take);
    add_with_copies(out, "facegood/" + take, audio::load_audio(wav),
                    read_facegood_track(dir, take), nullptr, config, speeds);
  }
  return out;
}

std::vector<fs::path> livelink_captures(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail("{}: not a folder", dir.string());
  std::vector<fs::path> csvs;
  for (const auto& entry : fs::directory_iterator(dir))
    if (ascii_lower(entry.path().extension().string()) == ".csv") csvs.push_back(entry.path());
  std::sort(csvs.begin(), csvs.end());
  if (csvs.empty()) fail("{}: no .csv files", dir.string());
  for (const auto& csv : csvs) {
    auto wav = fs::path(csv).replace_extension(".wav");
    if (!fs::exists(wav)) fail("{}: no audio beside it ({} missing)", csv.string(), wav.string());
  }
  return csvs;
}

face::FaceTrack read_livelink_capture(const fs::path& csv) {
  auto track = face::read_livelink_csv(csv);
  // Live Link timecodes are times of day; the WAV starts with the first row.
  track.start_time = 0.0;
  return track;
}

std::vector<Recording> read_livelink_folder(const fs::path& dir,
                                            const face::LipModelConfig& config,
                                            std::span<const double> speeds) {
  std::vector<Recording> out;
  for (const auto& csv : livelink_captures(dir)) {
    auto wav = fs::path(csv).replace_extension(".wav");
    auto track = read_livelink_capture(csv);
    // An alignment beside them (NAME.json from `orate align`) gives the phonemes.
    auto alignment = fs::path(csv).replace_extension(".json");
    std::optional<speech::SpeechTrack> phonemes;
    if (fs::exists(alignment)) phonemes = read_alignment_phonemes(alignment);
    add_with_copies(out, "livelink/" + csv.stem().string(), audio::load_audio(wav), track,
                    phonemes ? &*phonemes : nullptr, config, speeds);
  }
  return out;
}

std::vector<SyntheticUtterance> synthetic_utterances(const SyntheticOptions& options) {
  auto sentences = synthetic_sentences();
  std::size_t used =
      options.sentences > 0
          ? std::min<std::size_t>(sentences.size(), static_cast<std::size_t>(options.sentences))
          : sentences.size();
  if (options.sentences_per_recording < 1) fail("synthetic corpus: sentences_per_recording < 1");
  if (options.voices.empty() || options.rates_wpm.empty() || options.pitches.empty())
    fail("synthetic corpus: give at least one voice, rate and pitch");
  std::vector<SyntheticUtterance> out;
  int condition = 0;
  const auto group = static_cast<std::size_t>(options.sentences_per_recording);
  for (std::size_t begin = 0; begin < used; begin += group) {
    std::string text;
    for (std::size_t i = begin; i < std::min(used, begin + group); ++i)
      (text += sentences[i]) += " ";
    // Conditions rotate over the groups so every group is heard in every voice, at varied rates
    // and pitches, without the full product.
    for (std::size_t v = 0; v < options.voices.size(); ++v, ++condition) {
      SyntheticUtterance u;
      u.group = begin / group;
      u.text = text;
      u.tts.voice = options.voices[v];
      u.tts.rate_wpm =
          options.rates_wpm[static_cast<std::size_t>(condition) % options.rates_wpm.size()];
      u.tts.pitch =
          options.pitches[static_cast<std::size_t>(condition / 2) % options.pitches.size()];
      u.name =
          fmt::format("{:03d}-{}-{}wpm-p{}", u.group, u.tts.voice.empty() ? "default" : u.tts.voice,
                      u.tts.rate_wpm, u.tts.pitch);
      out.push_back(std::move(u));
    }
  }
  return out;
}

std::vector<Recording> synthetic_corpus(const face::LipModelConfig& config,
                                        const SyntheticOptions& options) {
  std::vector<Recording> out;
  for (const auto& u : synthetic_utterances(options)) {
    auto speech = speech::synthesize(u.text, u.tts);
    auto features = audio::extract_features(speech.audio, face::lip_feature_options(config));
    auto target = face::correct_articulation(face::coarticulate(speech, features, {}), speech, {});
    out.push_back(make_recording("synthetic/" + u.name, speech.audio, target, &speech, config));
  }
  return out;
}

Split split_by_recording(std::vector<Recording> recordings, const std::vector<std::string>& names,
                         double fraction, std::uint64_t seed) {
  if (!(fraction >= 0.0 && fraction < 1.0)) fail("validation fraction {} out of [0, 1)", fraction);
  // The originals decide; copies follow their source into training, or are dropped.
  std::vector<std::size_t> order;  // the originals (shuffled when the split is drawn), then copies
  for (std::size_t i = 0; i < recordings.size(); ++i)
    if (recordings[i].original()) order.push_back(i);
  std::vector<std::string> validating;
  if (!names.empty()) {
    for (const auto& n : names)
      if (std::none_of(order.begin(), order.end(),
                       [&](std::size_t i) { return recordings[i].name == n; }))
        fail("validation recording '{}' is not among the training data", n);
    validating = names;
  } else {
    std::mt19937_64 rng(seed);
    std::shuffle(order.begin(), order.end(), rng);
    std::size_t n_validation =
        static_cast<std::size_t>(std::round(fraction * static_cast<double>(order.size())));
    if (fraction > 0.0 && order.size() >= 2) n_validation = std::max<std::size_t>(n_validation, 1);
    for (std::size_t k = 0; k < n_validation; ++k) validating.push_back(recordings[order[k]].name);
  }
  auto validates = [&](const std::string& n) {
    return std::find(validating.begin(), validating.end(), n) != validating.end();
  };
  for (std::size_t i = 0; i < recordings.size(); ++i)
    if (!recordings[i].original() && !validates(recordings[i].source)) order.push_back(i);
  Split split;
  for (auto i : order)
    (recordings[i].original() && validates(recordings[i].name) ? split.validation : split.train)
        .push_back(std::move(recordings[i]));
  return split;
}

}  // namespace orate::train
