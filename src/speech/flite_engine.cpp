#include "flite_engine.hpp"

extern "C" {
#include <flite/flite.h>
cst_voice* register_cmu_us_slt(const char* voxdir);
cst_voice* register_cmu_us_kal16(const char* voxdir);
}

#include <map>
#include <mutex>

#include "orate/core/error.hpp"
#include "orate/core/handle.hpp"

namespace orate::speech::detail {

namespace {

std::mutex& flite_mutex() {
  static std::mutex mutex;
  return mutex;
}

cst_voice* voice_named(const std::string& name) {
  static bool initialised = [] {
    flite_init();
    return true;
  }();
  (void)initialised;
  static std::map<std::string, cst_voice*> voices;
  if (auto it = voices.find(name); it != voices.end()) return it->second;
  cst_voice* voice = nullptr;
  if (name == "slt") voice = register_cmu_us_slt(nullptr);
  if (name == "kal") voice = register_cmu_us_kal16(nullptr);
  if (!voice) fail("unknown flite voice '{}' (flite voices: slt, kal)", name);
  voices[name] = voice;
  return voice;
}

}  // namespace

std::vector<std::string> flite_voices() {
  return {"kal", "slt"};
}

FliteOutput flite_synthesize(std::string_view text, const std::string& voice_name) {
  std::lock_guard lock(flite_mutex());
  cst_voice* voice = voice_named(voice_name.empty() ? "slt" : voice_name);
  std::string buffer(text);
  CHandle<cst_utterance, delete_utterance> owned(flite_synth_text(buffer.c_str(), voice));
  if (!owned) fail("flite: synthesis failed");
  cst_utterance* utt = owned.get();
  FliteOutput out;
  cst_wave* wave = utt_wave(utt);
  if (wave) {
    out.sample_rate = wave->sample_rate;
    out.samples.assign(wave->samples, wave->samples + wave->num_samples * wave->num_channels);
  }
  std::map<const cst_item*, int> token_index;
  for (cst_item* token = relation_head(utt_relation(utt, "Token")); token;
       token = item_next(token)) {
    token_index[token] = static_cast<int>(out.tokens.size());
    out.tokens.push_back({item_feat_string(token, "name")});
  }
  for (cst_item* seg = relation_head(utt_relation(utt, "Segment")); seg; seg = item_next(seg)) {
    FliteSegment segment;
    segment.phone = item_feat_string(seg, "name");
    segment.end = item_feat_float(seg, "end");
    if (segment.phone != "pau") {
      const cst_item* token = path_to_item(seg, "R:SylStructure.parent.parent.R:Token.parent");
      if (auto it = token_index.find(token); it != token_index.end()) segment.token = it->second;
      segment.stress = ffeature_int(seg, "R:SylStructure.parent.stress");
    }
    out.segments.push_back(std::move(segment));
  }
  return out;
}

}  // namespace orate::speech::detail
