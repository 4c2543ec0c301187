#include <gtest/gtest.h>

#include "orate/core/error.hpp"
#include "orate/pipeline/analyze.hpp"

namespace orate::pipeline {
namespace {

TEST(Analyze, TextOnlyIsSynthesisedWithPhrasesAndFeatures) {
  AnalyzeRequest request;
  request.text = "Hello, I have three ideas.";
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.source, SpeechSource::synthesized);
  EXPECT_EQ(analysis.speech.language, "en-us");
  ASSERT_EQ(analysis.phrases.size(), 2u);
  EXPECT_EQ(analysis.phrases[0].text, "Hello,");
  EXPECT_LT(analysis.phrases[0].end, analysis.phrases[1].start + 1e-9);
  // 30 fps over the whole utterance
  EXPECT_EQ(analysis.features.frame_count,
            static_cast<int>(analysis.speech.audio.duration() * 30.0) + 1);
  auto json = to_json(analysis);
  for (auto key : {"duration", "language", "phonemes", "words", "phrases", "semantic",
                   "intentions", "features"})
    EXPECT_TRUE(json.contains(key)) << key;
  EXPECT_EQ(json["words"].size(), 5u);
  EXPECT_EQ(json["phonemes"][1]["symbol"], "HH");
  EXPECT_EQ(json["features"]["rms"].size(), static_cast<std::size_t>(analysis.features.frame_count));
}

TEST(Analyze, MandarinIsDetected) {
  AnalyzeRequest request;
  request.text = "我有三个想法。";
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.speech.language, "cmn");
  EXPECT_EQ(analysis.speech.words.size(), 6u);
}

TEST(Analyze, AudioAndTextAreAligned) {
  AnalyzeRequest tts;
  tts.text = "Please open the window.";
  tts.tts.voice = "m3";
  auto spoken = analyze(tts);
  AnalyzeRequest request;
  request.text = tts.text;
  request.audio = spoken.speech.audio;
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.source, SpeechSource::aligned);
  EXPECT_GT(analysis.confidence, 0.5);
  EXPECT_EQ(analysis.speech.words.size(), 4u);
}

TEST(Analyze, NonEnglishAudioAloneGivesFeaturesOnly) {
  AnalyzeRequest tts;
  tts.text = "你好";
  auto spoken = analyze(tts);
  AnalyzeRequest request;
  request.audio = spoken.speech.audio;
  request.language = "cmn";
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.source, SpeechSource::audio_only);
  EXPECT_TRUE(analysis.speech.words.empty());
  EXPECT_GT(analysis.features.frame_count, 0);
}

TEST(Analyze, NothingToAnalyseIsAnError) { EXPECT_THROW(analyze(AnalyzeRequest{}), Error); }

TEST(Analyze, SemanticTagsAndIntentionsAreTimed) {
  AnalyzeRequest request;
  request.text = "Hello, I have three ideas. I am so happy!";
  auto analysis = analyze(request);
  ASSERT_GE(analysis.semantic.size(), 4u);
  const TimedSemanticTag* three = nullptr;
  for (const auto& s : analysis.semantic)
    if (s.tag.kind == text::SemanticKind::three) three = &s;
  ASSERT_NE(three, nullptr);
  EXPECT_TRUE(three->timed);
  // the tag's time is its spoken word's, and the stroke is on its stressed vowel inside it
  const auto& word = analysis.speech.words[3];
  EXPECT_EQ(word.value.text, "three");
  EXPECT_DOUBLE_EQ(three->start, word.start);
  EXPECT_DOUBLE_EQ(three->end, word.end);
  EXPECT_GT(three->stroke, three->start);
  EXPECT_LT(three->stroke, three->end);
  bool on_stressed_vowel = false;
  for (const auto& p : analysis.speech.phonemes)
    on_stressed_vowel |= p.value.word == 3 && p.value.stress == 1 && p.start == three->stroke;
  EXPECT_TRUE(on_stressed_vowel);
  ASSERT_EQ(analysis.intentions.size(), 1u);
  EXPECT_EQ(analysis.intentions[0].intention.tag, text::IntentionTag::happiness);
  EXPECT_GT(analysis.intentions[0].start, analysis.phrases[1].end - 1e-9);
  auto json = to_json(analysis);
  EXPECT_EQ(json["semantic"][0]["kind"], "greeting");
  EXPECT_TRUE(json["semantic"][0].contains("stroke"));
  EXPECT_EQ(json["intentions"][0]["tag"], "happiness");
  EXPECT_EQ(json["sentences"].size(), 2u);
}

TEST(Analyze, MarkupIsStrippedBeforeSpeechAndPausesAreSilence) {
  AnalyzeRequest plain;
  plain.text = "Look there. Now go.";
  auto without = analyze(plain);
  AnalyzeRequest request;
  request.text = "Look [gesture:left]there. [pause 800ms] *Now* go.";
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.text, "Look there. Now go.");
  EXPECT_EQ(analysis.speech.words.size(), 4u);
  for (const auto& w : analysis.speech.words)
    EXPECT_EQ(analysis.text.substr(w.value.text_begin, w.value.text_end - w.value.text_begin), w.value.text);
  ASSERT_EQ(analysis.pauses.size(), 1u);
  EXPECT_TRUE(analysis.pauses[0].timed);
  EXPECT_NEAR(analysis.pauses[0].end - analysis.pauses[0].start, 0.8, 1e-3);
  // the words on either side of the pause are at least that far apart, and further than unpaused
  auto gap = [](const Analysis& a) { return a.speech.words[2].start - a.speech.words[1].end; };
  EXPECT_GE(gap(analysis), 0.8);
  EXPECT_GT(gap(analysis), gap(without) + 0.3);
  // the inserted silence is silent, and the phonemes there are SIL
  auto begin = static_cast<std::size_t>(analysis.pauses[0].start * 16000) + 10;
  auto end = static_cast<std::size_t>(analysis.pauses[0].end * 16000) - 10;
  for (auto i = begin; i < end; ++i) ASSERT_EQ(analysis.speech.audio.samples[i], 0.0f);
  auto at = find_at(analysis.speech.phonemes, (analysis.pauses[0].start + analysis.pauses[0].end) / 2);
  ASSERT_GE(at, 0);
  EXPECT_EQ(analysis.speech.phonemes[static_cast<std::size_t>(at)].value.symbol, "SIL");
  ASSERT_FALSE(analysis.semantic.empty());
  EXPECT_EQ(analysis.semantic[0].tag.kind, text::SemanticKind::left);
  EXPECT_EQ(analysis.semantic[0].word, "there");
  EXPECT_TRUE(analysis.semantic[0].tag.forced);
  EXPECT_GT(analysis.semantic[0].start, 0.0);
}

TEST(Analyze, MandarinTagsMapOntoCharacterWords) {
  AnalyzeRequest request;
  request.text = "请向左转，谢谢你们！";
  auto analysis = analyze(request);
  ASSERT_EQ(analysis.semantic.size(), 2u);
  EXPECT_EQ(analysis.semantic[0].tag.kind, text::SemanticKind::left);
  EXPECT_TRUE(analysis.semantic[0].timed);
  EXPECT_GT(analysis.semantic[0].end, analysis.semantic[0].start);
  EXPECT_GE(analysis.semantic[0].stroke, analysis.semantic[0].start);
  EXPECT_EQ(analysis.semantic[1].tag.kind, text::SemanticKind::thanks);
}

TEST(Analyze, MarkupErrorsAndMarkupOnlyText) {
  AnalyzeRequest request;
  request.text_name = "--text";
  request.text = "Hello [wave] there";
  try {
    analyze(request);
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with("--text: unknown markup '[wave]' at byte 6"));
  }
  request.text = "[pause 400ms]";
  try {
    analyze(request);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--text: text has no words to speak once its markup is removed");
  }
  request.text = "Hello [wave] there";
  request.markup = false;
  EXPECT_EQ(analyze(request).speech.words.size(), 3u);
}

}  // namespace
}  // namespace orate::pipeline

#include "orate/face/arkit.hpp"
#include "orate/pipeline/animate.hpp"

namespace orate::pipeline {
namespace {

TEST(Animate, TextGivesALipSyncedFaceAtTheAnimationRate) {
  AnimateRequest request;
  request.analyze.text = "Bob bought a map.";
  auto performance = animate(request);
  const auto& face = performance.face;
  EXPECT_EQ(face.fps, 30.0);
  EXPECT_EQ(face.frame_count, performance.analysis.features.frame_count);
  // The jaw opens during speech and the lips close on the first /b/.
  float max_jaw = 0.0f;
  for (int i = 0; i < face.frame_count; ++i)
    max_jaw = std::max(max_jaw, face.at(i, face::BlendShape::jawOpen));
  EXPECT_GT(max_jaw, 0.2f);
  const auto& b = performance.analysis.speech.phonemes[1];
  ASSERT_EQ(b.value.symbol, "B");
  int mid = static_cast<int>(std::lround((b.start + b.end) / 2 * face.fps));
  EXPECT_GT(face.at(mid, face::BlendShape::mouthClose), 0.0f);
  auto json = to_json(performance);
  ASSERT_TRUE(json.contains("face"));
  EXPECT_EQ(json["face"]["channels"].size(), 52u);
  EXPECT_EQ(json["face"]["frames"].size(), static_cast<std::size_t>(face.frame_count));
}

TEST(Animate, SynthesisedSpeechHasALeadInAndATail) {
  AnimateRequest request;
  request.analyze.text = "Hello there, my friends.";
  const Performance performance = animate(request);
  const auto& speech = performance.analysis.speech;
  speech::check_track(speech);
  ASSERT_FALSE(speech.words.empty());
  const AnalyzeRequest defaults;
  EXPECT_NEAR(speech.words.front().start, defaults.lead_seconds, 1e-3);
  EXPECT_NEAR(speech.audio.duration(), speech.words.back().end + defaults.tail_seconds, 1e-3);
  EXPECT_EQ(performance.face.frame_count, performance.analysis.features.frame_count);
  EXPECT_NEAR(performance.analysis.features.frame_count / 30.0, speech.audio.duration(), 0.05);
  // The words' times moved with the speech: the phrases lie after the lead.
  for (const auto& phrase : performance.analysis.phrases)
    EXPECT_GE(phrase.start, defaults.lead_seconds - 1e-3);
  // Off: the speech as espeak-ng makes it (it starts speaking at once).
  AnimateRequest plain = request;
  plain.analyze.lead_seconds = plain.analyze.tail_seconds = 0.0;
  const Performance as_is = animate(plain);
  EXPECT_LT(as_is.analysis.speech.words.front().start, 0.2);
  EXPECT_LT(as_is.analysis.speech.audio.duration(), speech.audio.duration() - 0.3);
  // Given audio keeps its own timing.
  AnimateRequest aligned;
  aligned.analyze.text = request.analyze.text;
  aligned.analyze.audio = as_is.analysis.speech.audio;
  const Performance given = animate(aligned);
  EXPECT_LT(given.analysis.speech.words.front().start, 0.2);
  EXPECT_NEAR(given.analysis.speech.audio.duration(), as_is.analysis.speech.audio.duration(), 1e-3);
  plain.analyze.tail_seconds = 6.0;
  EXPECT_THROW(animate(plain), Error);
}

TEST(Animate, AudioWithoutWordsStillMovesTheMouth) {
  AnalyzeRequest tts;
  tts.text = "你好，我们开始吧。";
  auto spoken = analyze(tts);
  AnimateRequest request;
  request.analyze.audio = spoken.speech.audio;
  request.analyze.language = "cmn";
  auto performance = animate(request);
  float max_jaw = 0.0f;
  for (int i = 0; i < performance.face.frame_count; ++i)
    max_jaw = std::max(max_jaw, performance.face.at(i, face::BlendShape::jawOpen));
  EXPECT_GT(max_jaw, 0.1f);
}

}  // namespace
}  // namespace orate::pipeline
