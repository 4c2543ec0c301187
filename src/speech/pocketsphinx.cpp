// pocketsphinx 0.8+5prealpha behind the speech module: phone-level forced alignment and English
// word recognition with the en-us model of Debian's pocketsphinx-en-us.
//
// This version has no public alignment API, so alignment is built from public pieces: a
// dictionary whose words are the phones themselves ("aa AA", ...), a grammar that is the
// transcript's phones in order with an optional silence word between words, and the segment
// iterator, which then yields one segment per phone with its frames and acoustic score.
#include "pocketsphinx.hpp"

#include <pocketsphinx.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fsg_model.h>
#include <sphinxbase/logmath.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>

#include "orate/core/strings.hpp"
#include "orate/core/error.hpp"
#include "orate/core/handle.hpp"

namespace orate::speech::detail {
namespace {

// The front end runs at 100 frames per second (passed explicitly as -frate), each frame a
// 25.6 ms window starting at frame * 10 ms.
constexpr Seconds kFrameSeconds = 0.01;

// Segment starts taken as first frame * 10 ms come out early: a frame's window is centred
// 12.8 ms after that time, and the Viterbi path enters the next phone on the first frame that
// looks more like it. Measured on phone and word boundaries (signed error = ours - truth):
//   espeak-ng, 6 sentences x 3 voice/rate settings (en-us 175 wpm, en-us+f3 150, en 200), 714
//   boundaries against the synthesiser's own phoneme times: raw mean -16.0 ms, median -14 ms;
//   the shared TTS sample against its Gentle alignment, 64 boundaries: raw mean -14.8 ms,
//   median -15 ms.
// +13 ms minimises the mean absolute error on the espeak set (20.8 -> 16.0 ms; median 11 ms,
// p95 45 ms) and brings the Gentle set from 19.5 to 15.8 ms (median 13, p95 37). Every boundary
// between two items moves this much later.
constexpr Seconds kBoundaryCorrection = 0.013;

// Path scores are kept in log-base-1.0001 units shifted right by 10 bits (SENSCR_SHIFT in the
// library's private hmm.h) so that senone scores fit in 16 bits.
constexpr int kScoreShift = 10;

// Beam widths tried in order (beam, phone and word-exit beams alike) until a path through the
// whole grammar survives pruning. The right transcript passes with the first; a badly wrong one
// may need the last (about 3x the time).
constexpr std::array<double, 3> kAlignBeams = {1e-60, 1e-120, 1e-200};

// The 39 ARPAbet phones of cmudict-en-us.dict: the en-us model's CI phones less SIL and the
// noise models.
constexpr std::array<std::string_view, 39> kPhones = {
    "AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D", "DH", "EH", "ER", "EY",
    "F",  "G",  "HH", "IH", "IY", "JH", "K",  "L",  "M", "N",  "NG", "OW", "OY",
    "P",  "R",  "S",  "SH", "T",  "TH", "UH", "UW", "V", "W",  "Y",  "Z",  "ZH"};

// The aligner dictionary's word for the optional silence between words (phone SIL).
constexpr std::string_view kSilenceWord = "sil";

constexpr std::string_view kSearchName = "orate_align";

// Transition probability of the optional silence between words (the phone chain itself has
// probability 1, so the language score only ever charges for silences).
constexpr double kSilenceProbability = 0.5;

// sphinxbase keeps process-wide state (its log handle) that decoder creation touches, and is not
// documented as thread-safe: creating decoders and building searches go through this lock.
// Decoding itself runs unlocked, one decoder per caller.
std::mutex& library_mutex() {
  static std::mutex mutex;
  return mutex;
}

using DecoderPtr = CHandle<ps_decoder_t, ps_free>;
using ConfigPtr = CHandle<cmd_ln_t, cmd_ln_free_r>;

// Decoders are kept and lent to one caller at a time; concurrent callers get their own. Loading
// measured (warm page cache): aligner 7-11 ms, recogniser (language model and 134k-word
// dictionary) 225-380 ms.
class DecoderPool {
 public:
  explicit DecoderPool(std::function<DecoderPtr()> make) : make_(std::move(make)) {}

  class Lease {
   public:
    Lease(DecoderPool& pool, DecoderPtr decoder) : pool_(&pool), decoder_(std::move(decoder)) {}
    Lease(Lease&&) = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease() {
      if (decoder_) pool_->give_back(std::move(decoder_));
    }
    ps_decoder_t* get() const { return decoder_.get(); }
    // A decoder left in an unknown state (failure mid-utterance) is not lent again.
    void discard() { decoder_.reset(); }

   private:
    DecoderPool* pool_;
    DecoderPtr decoder_;
  };

  Lease acquire() {
    {
      std::lock_guard lock(mutex_);
      if (!idle_.empty()) {
        DecoderPtr decoder = std::move(idle_.back());
        idle_.pop_back();
        return Lease(*this, std::move(decoder));
      }
    }
    return Lease(*this, make_());  // outside the pool's lock: loading takes a while
  }

 private:
  void give_back(DecoderPtr decoder) {
    std::lock_guard lock(mutex_);
    idle_.push_back(std::move(decoder));
  }

  std::function<DecoderPtr()> make_;
  std::mutex mutex_;
  std::vector<DecoderPtr> idle_;
};

// One pool per purpose and model folder (the folder can change through the environment).
DecoderPool& pool_for(const std::string& key, std::function<DecoderPtr()> make) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<DecoderPool>> pools;
  std::lock_guard lock(mutex);
  auto& pool = pools[key];
  if (!pool) pool = std::make_unique<DecoderPool>(std::move(make));
  return *pool;
}

DecoderPtr make_decoder(const std::string& model_dir, std::vector<std::string> arguments) {
  // Defaults that do not suit us are turned off. Silence removal (voice activity detection) drops
  // frames, shifting every later time (and recognised nothing on the shared sample). Noise
  // removal carries its noise estimate from one utterance to the next, so a reused decoder gave
  // slightly different alignments and words for the same audio; without it the results are
  // repeatable, with the same alignment accuracy and, on the shared sample, fewer recognition
  // errors (4 instead of 7 of 29). feat.params asks for batch CMN, which process_utterance
  // serves by giving the whole utterance at once.
  arguments.insert(arguments.begin(),
                   {"-hmm", model_dir + "/en-us", "-remove_silence", "no", "-remove_noise", "no",
                    "-frate", "100", "-samprate", "16000"});
  std::vector<char*> argv;
  argv.reserve(arguments.size());
  for (auto& argument : arguments) argv.push_back(argument.data());

  std::lock_guard lock(library_mutex());
  // Logging off for the whole process, once (not with -logfn: that reopens the global log file
  // on every decoder).
  static std::once_flag quiet;
  std::call_once(quiet, [] { err_set_logfp(nullptr); });
  ConfigPtr config(
      cmd_ln_parse_r(nullptr, ps_args(), static_cast<int32>(argv.size()), argv.data(), TRUE));
  if (!config) fail("pocketsphinx: invalid decoder configuration");
  DecoderPtr decoder(ps_init(config.get()));  // the decoder holds its own reference
  if (!decoder) {
    fail(
        "{}: pocketsphinx cannot load the en-us model from this folder (reinstall "
        "pocketsphinx-en-us or set ORATE_POCKETSPHINX_MODEL_DIR)",
        model_dir);
  }
  return decoder;
}

// A decoder whose words are the phones. Its dictionary file only lives while the decoder loads.
DecoderPtr make_aligner(const std::string& model_dir) {
  std::error_code error;
  const auto dir = std::filesystem::temp_directory_path(error);
  if (error) fail("pocketsphinx aligner: no temporary folder: {}", error.message());
  static std::atomic<unsigned> counter{0};
  const auto dict_path = dir / ("orate-phones-" + std::to_string(::getpid()) + "-" +
                                std::to_string(counter.fetch_add(1)) + ".dict");
  {
    std::ofstream dict(dict_path);
    for (auto phone : kPhones) dict << ascii_lower(phone) << ' ' << phone << '\n';
    dict << kSilenceWord << " SIL\n";
    if (!dict) fail("{}: cannot write the aligner's phone dictionary", dict_path.string());
  }
  std::vector<std::string> arguments = {
      "-dict", dict_path.string(),
      // Silence only where the grammar allows it (between words), never inside a word.
      "-fsgusefiller", "no",
      // The Viterbi path itself: a lattice pass adds nothing for a linear grammar.
      "-bestpath", "no",
      // Score every senone in every frame, so that acoustic scores (normalised per frame by
      // the best senone evaluated) are relative to the best of the whole model, not of the
      // few phones the grammar keeps active; without it a one-word transcript over a whole
      // sentence scores better than the right one. About 2.5x the decoding time.
      "-compallsen", "yes"};
  DecoderPtr decoder;
  try {
    decoder = make_decoder(model_dir, std::move(arguments));
  } catch (...) {
    std::filesystem::remove(dict_path, error);
    throw;
  }
  std::filesystem::remove(dict_path, error);
  return decoder;
}

DecoderPtr make_recognizer(const std::string& model_dir) {
  return make_decoder(
      model_dir, {"-lm", model_dir + "/en-us.lm.bin", "-dict", model_dir + "/cmudict-en-us.dict"});
}

std::vector<int16_t> to_pcm16(const audio::AudioBuffer& audio) {
  std::vector<int16_t> pcm(audio.samples.size());
  std::transform(audio.samples.begin(), audio.samples.end(), pcm.begin(), [](float x) {
    const float clamped = std::isfinite(x) ? std::clamp(x, -1.0f, 1.0f) : 0.0f;
    return static_cast<int16_t>(std::lround(clamped * 32767.0f));
  });
  return pcm;
}

void check_rate(const audio::AudioBuffer& audio, std::string_view what) {
  if (audio.sample_rate != audio::kInternalSampleRate) {
    fail("pocketsphinx {}: audio is at {} Hz, the en-us model needs {} Hz (resample first)", what,
         audio.sample_rate, audio::kInternalSampleRate);
  }
}

// Runs one whole utterance through the decoder's current search. False when the decoder refuses.
bool process_utterance(ps_decoder_t* decoder, const std::vector<int16_t>& pcm) {
  if (ps_start_utt(decoder) < 0) return false;
  const int processed = ps_process_raw(decoder, pcm.data(), pcm.size(), FALSE, TRUE);
  const int ended = ps_end_utt(decoder);
  return processed >= 0 && ended >= 0;
}

struct Segment {
  std::string word;
  int first_frame = 0;
  int last_frame = 0;  // inclusive
  int32 acoustic_score = 0;
};

std::vector<Segment> segments_of(ps_decoder_t* decoder) {
  std::vector<Segment> segments;
  for (ps_seg_t* it = ps_seg_iter(decoder); it != nullptr; it = ps_seg_next(it)) {
    const char* word = ps_seg_word(it);
    // Null transitions, should a grammar have them, come as "(NULL)" segments owning no frames.
    if (word == nullptr || std::string_view(word) == "(NULL)") continue;
    Segment segment;
    segment.word = word;
    ps_seg_frames(it, &segment.first_frame, &segment.last_frame);
    int32 language_score = 0;
    int32 backoff = 0;
    ps_seg_prob(it, &segment.acoustic_score, &language_score, &backoff);
    segments.push_back(std::move(segment));
  }
  return segments;
}

// <s>, </s>, <sil>, [NOISE], [SPEECH], and noise phones should they ever surface as words.
bool is_filler(std::string_view word) {
  return word.empty() || word.front() == '<' || word.front() == '[' || word.front() == '+';
}

// "AH0" -> "AH"; "ah" -> "AH".
std::string canonical_phone(std::string_view phone) {
  while (!phone.empty() && std::isdigit(static_cast<unsigned char>(phone.back()))) {
    phone.remove_suffix(1);
  }
  return ascii_upper(phone);
}

struct GrammarPhone {
  std::string symbol;  // canonical, upper case
  int word = -1;
};

struct FsgFree {
  void operator()(fsg_model_t* fsg) const { fsg_model_free(fsg); }
};

// The transcript as a chain of states, one phone per transition, with a silence self-loop on
// the start, the final state and every state between two words: optional (and repeatable)
// silence between words only. Built directly rather than through JSGF, whose parser in this
// version leaks its grammar (about 20 kB per call).
std::unique_ptr<fsg_model_t, FsgFree> linear_grammar(const std::vector<GrammarPhone>& phones,
                                                     logmath_t* logmath, float language_weight) {
  const auto n_states = static_cast<int32>(phones.size() + 1);
  std::unique_ptr<fsg_model_t, FsgFree> fsg(
      fsg_model_init(kSearchName.data(), logmath, language_weight, n_states));
  if (!fsg) fail("pocketsphinx aligner: cannot build the alignment grammar");
  const auto silence_logp = static_cast<int32>(
      static_cast<double>(logmath_log(logmath, kSilenceProbability)) * language_weight);
  const int32 silence = fsg_model_word_add(fsg.get(), kSilenceWord.data());
  fsg_model_trans_add(fsg.get(), 0, 0, silence_logp, silence);
  for (std::size_t i = 0; i < phones.size(); ++i) {
    const auto from = static_cast<int32>(i);
    const int32 word = fsg_model_word_add(fsg.get(), ascii_lower(phones[i].symbol).c_str());
    fsg_model_trans_add(fsg.get(), from, from + 1, 0, word);
    const bool word_ends = i + 1 == phones.size() || phones[i + 1].word != phones[i].word;
    if (word_ends) fsg_model_trans_add(fsg.get(), from + 1, from + 1, silence_logp, silence);
  }
  fsg->start_state = 0;
  fsg->final_state = n_states - 1;
  return fsg;
}

// Segments to contiguous phones covering [0, duration], boundary correction applied. Nullopt
// when the path does not spell the whole grammar: the search then stopped short of the final
// state and backtraced from the best partial path.
std::optional<AcousticAlignment> to_alignment(const std::vector<Segment>& segments,
                                              const std::vector<GrammarPhone>& expected,
                                              Seconds duration, logmath_t* logmath) {
  AcousticAlignment alignment;
  auto& phones = alignment.phones;
  auto add = [&phones](std::string symbol, int word, Seconds start, Seconds end) {
    if (!phones.empty() && symbol == "SIL" && phones.back().symbol == "SIL") {
      phones.back().end = end;
      return;
    }
    phones.push_back({std::move(symbol), word, start, end});
  };
  std::size_t next = 0;
  long frames = 0;
  double score = 0.0;
  for (const auto& segment : segments) {
    if (segment.last_frame < segment.first_frame) continue;
    const Seconds start = segment.first_frame * kFrameSeconds;
    const Seconds end = (segment.last_frame + 1) * kFrameSeconds;
    frames += segment.last_frame - segment.first_frame + 1;
    score += logmath_log_to_ln(logmath, segment.acoustic_score) * (1 << kScoreShift);
    const Seconds covered = phones.empty() ? 0.0 : phones.back().end;
    if (start > covered + 1e-9) add("SIL", -1, covered, start);
    if (is_filler(segment.word) || segment.word == kSilenceWord) {
      add("SIL", -1, start, end);
      continue;
    }
    if (next >= expected.size() || canonical_phone(segment.word) != expected[next].symbol) {
      return std::nullopt;
    }
    add(expected[next].symbol, expected[next].word, start, end);
    ++next;
  }
  if (next != expected.size() || phones.empty() || frames == 0) return std::nullopt;
  alignment.mean_frame_score = score / static_cast<double>(frames);

  // The front end drops the last partial window: a tail of a frame or two goes to the last
  // item, a longer one (should the decoder stop early) to a silence.
  if (duration - phones.back().end > 2 * kFrameSeconds) add("SIL", -1, phones.back().end, duration);
  phones.front().start = 0.0;
  for (std::size_t i = 1; i < phones.size(); ++i) {
    const Seconds boundary = std::clamp(phones[i].start + kBoundaryCorrection,
                                        std::min(phones[i - 1].start, duration), duration);
    phones[i - 1].end = boundary;
    phones[i].start = boundary;
  }
  phones.back().end = duration;
  return alignment;
}

}  // namespace

std::string pocketsphinx_model_dir() {
  std::string dir;
  if (const char* env = std::getenv("ORATE_POCKETSPHINX_MODEL_DIR"); env && *env) {
    dir = env;
  } else {
#ifdef ORATE_POCKETSPHINX_MODEL_DIR
    dir = ORATE_POCKETSPHINX_MODEL_DIR;
#endif
  }
  if (dir.empty()) {
    fail(
        "pocketsphinx: no model folder known (set ORATE_POCKETSPHINX_MODEL_DIR to the folder "
        "holding en-us/)");
  }
  std::error_code error;
  if (!std::filesystem::exists(std::filesystem::path(dir) / "en-us" / "mdef", error)) {
    fail(
        "{}: not a pocketsphinx model folder (en-us/mdef missing; install pocketsphinx-en-us "
        "or set ORATE_POCKETSPHINX_MODEL_DIR)",
        dir);
  }
  return dir;
}

CmuDictionary::CmuDictionary() {
  const auto path = std::filesystem::path(pocketsphinx_model_dir()) / "cmudict-en-us.dict";
  std::ifstream in(path);
  if (!in) fail("{}: cannot open the pronouncing dictionary", path.string());
  std::string line;
  while (std::getline(in, line)) {
    if (auto comment = line.find('#'); comment != std::string::npos) line.resize(comment);
    std::size_t pos = 0;
    auto next_token = [&]() -> std::string_view {
      while (pos < line.size() && std::isspace(static_cast<unsigned char>(line[pos]))) ++pos;
      const std::size_t begin = pos;
      while (pos < line.size() && !std::isspace(static_cast<unsigned char>(line[pos]))) ++pos;
      return std::string_view(line).substr(begin, pos - begin);
    };
    std::string_view word = next_token();
    if (word.empty()) continue;
    // "read(2)" is the second pronunciation of "read".
    if (word.back() == ')') {
      if (auto open = word.rfind('('); open != std::string_view::npos && open > 0) {
        word = word.substr(0, open);
      }
    }
    std::vector<std::string> phones;
    for (auto phone = next_token(); !phone.empty(); phone = next_token()) {
      phones.emplace_back(phone);
    }
    if (!phones.empty()) entries_[ascii_lower(word)].push_back(std::move(phones));
  }
  if (entries_.empty()) fail("{}: no pronunciations found", path.string());
}

const CmuDictionary& CmuDictionary::instance() {
  static const CmuDictionary dictionary;
  return dictionary;
}

std::vector<std::vector<std::string>> CmuDictionary::lookup(std::string_view word) const {
  auto it = entries_.find(ascii_lower(word));
  return it == entries_.end() ? std::vector<std::vector<std::string>>{} : it->second;
}

std::optional<AcousticAlignment> align_phones(const audio::AudioBuffer& audio,
                                              const std::vector<WordToAlign>& words) {
  check_rate(audio, "aligner");
  std::vector<GrammarPhone> expected;
  for (std::size_t w = 0; w < words.size(); ++w) {
    for (const auto& phone : words[w].phones) {
      std::string symbol = canonical_phone(phone);
      if (std::find(kPhones.begin(), kPhones.end(), symbol) == kPhones.end()) {
        fail("pocketsphinx aligner: word {} has phone '{}', which the en-us model does not know", w,
             phone);
      }
      expected.push_back({std::move(symbol), static_cast<int>(w)});
    }
  }
  const std::string model_dir = pocketsphinx_model_dir();
  if (audio.samples.empty()) return std::nullopt;
  const auto pcm = to_pcm16(audio);

  auto& pool = pool_for("align:" + model_dir, [model_dir] { return make_aligner(model_dir); });
  auto lease = pool.acquire();
  ps_decoder_t* decoder = lease.get();
  cmd_ln_t* config = ps_get_config(decoder);
  for (double beam : kAlignBeams) {
    {
      std::lock_guard lock(library_mutex());
      // The search reads its beams from the configuration when it is built.
      cmd_ln_set_float_r(config, "-beam", beam);
      cmd_ln_set_float_r(config, "-pbeam", beam);
      cmd_ln_set_float_r(config, "-wbeam", beam);
      auto grammar = linear_grammar(expected, ps_get_logmath(decoder),
                                    static_cast<float>(cmd_ln_float32_r(config, "-lw")));
      // The search takes its own reference to the grammar.
      if (ps_set_fsg(decoder, kSearchName.data(), grammar.get()) < 0 ||
          ps_set_search(decoder, kSearchName.data()) < 0) {
        lease.discard();
        fail("pocketsphinx aligner: the decoder refused the alignment grammar");
      }
    }
    if (!process_utterance(decoder, pcm)) {
      lease.discard();
      fail("pocketsphinx aligner: decoding failed");
    }
    if (auto alignment = to_alignment(segments_of(decoder), expected, audio.duration(),
                                      ps_get_logmath(decoder))) {
      return alignment;
    }
  }
  return std::nullopt;
}

std::vector<std::string> recognize_words(const audio::AudioBuffer& audio) {
  check_rate(audio, "recogniser");
  const std::string model_dir = pocketsphinx_model_dir();
  if (audio.samples.empty()) return {};
  const auto pcm = to_pcm16(audio);
  auto& pool =
      pool_for("recognize:" + model_dir, [model_dir] { return make_recognizer(model_dir); });
  auto lease = pool.acquire();
  if (!process_utterance(lease.get(), pcm)) {
    lease.discard();
    fail("pocketsphinx recogniser: decoding failed");
  }
  std::vector<std::string> words;
  for (auto& segment : segments_of(lease.get())) {
    std::string word = std::move(segment.word);
    if (is_filler(word)) continue;
    // "read(2)": an alternative pronunciation of "read".
    if (auto open = word.find('('); open != std::string::npos && open > 0) word.resize(open);
    words.push_back(ascii_lower(word));
  }
  return words;
}

}  // namespace orate::speech::detail
