// LiveSession (live_session.hpp): the live engine without networking, driven by a simulated
// clock as the server drives it with the wall clock, on the built-in motion database.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "orate/face/arkit.hpp"
#include "orate/motion/default_skeleton.hpp"
#include "orate/pipeline/analyze.hpp"
#include "orate/pipeline/default_motion_database.hpp"
#include "orate/server/live_session.hpp"
#include "orate/server/protocol.hpp"
#include "test_data.hpp"

namespace orate::server {
namespace {

using ::testing::HasSubstr;

// A rotation quaternion's norm, sent as floats.
constexpr double kUnitQuaternionTolerance = 1e-4;
// The per-frame change at a chunk boundary (face weights, joint rotations) is at most this many
// times the largest change between frames of one chunk: a seam would be a jump well above it.
constexpr double kSeamFactor = 2.0;
// Around a boundary: the frames each side compared with it, and what a change may exceed their
// largest by in any case (a blink closes the eyes in a frame or two: weights; radians).
constexpr std::size_t kSeamNeighbourhood = 4;
constexpr double kFaceSeamFloor = 0.02;
constexpr double kJointSeamFloor = 0.01;
// jawOpen's range over a spoken sentence at least (its lips move).
constexpr float kMinJawRange = 0.1f;
// Frames after an interrupt until the avatar is idle: the documented "frame after the next".
constexpr int kFramesToIdle = 3;
// Audio chunks join within a sample.
constexpr double kAudioJoinSeconds = 1.0 / audio::kInternalSampleRate + 1e-9;
// Work calls in one step at most: more means the session wants work it never does.
constexpr int kMaxWorkPerStep = 50;

const body::MotionDatabase& db() { return pipeline::default_motion_database(); }

int jaw_open() {
  const auto shape = face::find_blend_shape("jawOpen");
  EXPECT_TRUE(shape.has_value());
  return face::index(*shape);
}

// One step of output, with the clock it was taken at.
struct Step {
  double now = 0.0;
  LiveOutput out;
};

// Drives a session as the server does, on a simulated clock: one step per frame period, work
// made synchronously before taking what is due (so the session never falls behind).
class Driver {
 public:
  explicit Driver(LiveSession& session) : session_(session), fps_(session.options().fps) {}

  double now() const { return static_cast<double>(step_) / fps_; }

  void step() {
    const double t = now();
    int work = 0;
    while (session_.wants_work(t)) {
      session_.work(t);
      if (++work > kMaxWorkPerStep) {
        ADD_FAILURE() << "wants_work stays true at t = " << t;
        break;
      }
    }
    Step s{t, session_.take_due(t)};
    // Exactly the frame whose time has come, in order, never early.
    EXPECT_EQ(s.out.frames.size(), 1u) << "at t = " << t;
    for (const LiveFrame& f : s.out.frames) {
      EXPECT_EQ(f.index, next_frame_) << "at t = " << t;
      EXPECT_LE(static_cast<double>(f.index) / fps_, t + 1e-9);
      next_frame_ = f.index + 1;
      frames.push_back(f);
      frame_step.push_back(steps.size());
    }
    for (const LiveEvent& e : s.out.events) events.push_back(e);
    for (const LiveAudio& a : s.out.audio) {
      audio.push_back(a);
      audio_step.push_back(steps.size());
    }
    steps.push_back(std::move(s));
    ++step_;
  }
  void run(double seconds) {
    const auto n = static_cast<int>(std::lround(seconds * fps_));
    for (int k = 0; k < n; ++k) step();
  }
  // Steps until `done` holds (at most `seconds`); false when it never did.
  template <typename F>
  bool run_until(F&& done, double seconds) {
    const auto n = static_cast<int>(std::lround(seconds * fps_));
    for (int k = 0; k < n; ++k) {
      if (done()) return true;
      step();
    }
    return done();
  }
  bool has_event(const std::string& id, const std::string& event) const {
    return std::any_of(events.begin(), events.end(),
                       [&](const LiveEvent& e) { return e.id == id && e.event == event; });
  }
  const LiveEvent* find_event(const std::string& id, const std::string& event) const {
    for (const LiveEvent& e : events)
      if (e.id == id && e.event == event) return &e;
    return nullptr;
  }
  // The frames of one utterance: [first, end) indices into frames.
  std::pair<std::size_t, std::size_t> span_of(const std::string& id) const {
    std::size_t first = frames.size(), end = frames.size();
    for (std::size_t f = 0; f < frames.size(); ++f) {
      if (frames[f].utterance == id && first == frames.size()) first = f;
      if (first != frames.size() && frames[f].utterance != id) {
        end = f;
        break;
      }
    }
    return {first, end};
  }

  std::vector<LiveFrame> frames;
  std::vector<std::size_t> frame_step;  // the step each frame came in
  std::vector<LiveEvent> events;
  std::vector<LiveAudio> audio;
  std::vector<std::size_t> audio_step;
  std::vector<Step> steps;

 private:
  LiveSession& session_;
  double fps_;
  int step_ = 0;
  std::int64_t next_frame_ = 0;
};

double face_change(const LiveFrame& a, const LiveFrame& b) {
  double out = 0.0;
  for (std::size_t k = 0; k < a.face.size(); ++k)
    out = std::max(out, static_cast<double>(std::abs(a.face[k] - b.face[k])));
  return out;
}

// The largest rotation (radians) of any joint between two frames.
double joint_change(const LiveFrame& a, const LiveFrame& b) {
  double out = 0.0;
  for (std::size_t j = 0; j < a.joints.size() && j < b.joints.size(); ++j) {
    double dot = 0.0;
    for (std::size_t k = 0; k < 4; ++k) dot += static_cast<double>(a.joints[j][k]) * b.joints[j][k];
    out = std::max(out, 2.0 * std::acos(std::min(1.0, std::abs(dot))));
  }
  return out;
}

void expect_unit_quaternions(const std::vector<LiveFrame>& frames, std::size_t joints) {
  for (const LiveFrame& f : frames) {
    ASSERT_EQ(f.joints.size(), joints) << "frame " << f.index;
    for (std::size_t j = 0; j < f.joints.size(); ++j) {
      double norm = 0.0;
      for (float v : f.joints[j]) {
        ASSERT_TRUE(std::isfinite(v)) << "frame " << f.index << " joint " << j;
        norm += static_cast<double>(v) * v;
      }
      ASSERT_NEAR(std::sqrt(norm), 1.0, kUnitQuaternionTolerance)
          << "frame " << f.index << " joint " << j;
    }
    for (float w : f.face) ASSERT_TRUE(w >= 0.0f && w <= 1.0f) << "frame " << f.index;
    for (float r : f.head) ASSERT_TRUE(std::isfinite(r)) << "frame " << f.index;
    for (float r : f.root) ASSERT_TRUE(std::isfinite(r)) << "frame " << f.index;
  }
}

class LiveSessionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { db(); }  // built or loaded once
};

TEST_F(LiveSessionTest, IdlesBeforeAnySay) {
  LiveSession session(db(), {});
  EXPECT_EQ(session.joint_names().size(), static_cast<std::size_t>(db().skeleton.size()));
  EXPECT_EQ(session.joint_parents().size(), session.joint_names().size());
  EXPECT_EQ(session.joint_offsets().size(), session.joint_names().size());
  Driver driver(session);
  driver.run(3.0);
  ASSERT_EQ(driver.frames.size(), 90u);
  EXPECT_EQ(session.frames_sent(), 90);
  for (const LiveFrame& f : driver.frames) EXPECT_TRUE(f.utterance.empty()) << f.index;
  EXPECT_TRUE(driver.events.empty());
  EXPECT_TRUE(driver.audio.empty());
  expect_unit_quaternions(driver.frames, session.joint_names().size());
  // Alive: the body moves (idle motion), not a frozen pose.
  double moved = 0.0;
  for (std::size_t f = 1; f < driver.frames.size(); ++f)
    moved = std::max(moved, joint_change(driver.frames[f - 1], driver.frames[f]));
  EXPECT_GT(moved, 0.0);
}

TEST_F(LiveSessionTest, SpeaksAnUtterance) {
  LiveSession session(db(), {});
  Driver driver(session);
  driver.run(0.5);
  const std::string text = "Hello, I have three ideas. The first one is simple. The second is not.";
  session.say("hello", text, true, driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("hello", "finished"); }, 20.0));
  driver.run(0.5);

  // Events: queued, started, finished, in that order, once each.
  std::vector<std::string> kinds;
  for (const LiveEvent& e : driver.events) {
    EXPECT_EQ(e.id, "hello");
    kinds.push_back(e.event);
  }
  EXPECT_THAT(kinds, ::testing::ElementsAre("queued", "started", "finished"));
  const LiveEvent* queued = driver.find_event("hello", "queued");
  const LiveEvent* started = driver.find_event("hello", "started");
  const LiveEvent* finished = driver.find_event("hello", "finished");
  ASSERT_TRUE(queued && started && finished);
  EXPECT_NEAR(queued->time, 0.5, 1e-9);
  EXPECT_GE(started->time, queued->time);
  EXPECT_GT(finished->time, started->time);

  // The utterance's frames: one run, idle before and after; started at its first frame (in the
  // same step), finished at the first idle frame after it.
  const auto [first, end] = driver.span_of("hello");
  ASSERT_LT(first, end);
  ASSERT_LT(end, driver.frames.size());
  for (std::size_t f = 0; f < driver.frames.size(); ++f)
    EXPECT_EQ(driver.frames[f].utterance, f >= first && f < end ? "hello" : "") << f;
  const double fps = session.options().fps;
  EXPECT_NEAR(started->time, static_cast<double>(driver.frames[first].index) / fps, 1e-9);
  EXPECT_NEAR(finished->time, static_cast<double>(driver.frames[end].index) / fps, 1e-9);
  EXPECT_NEAR(finished->duration, static_cast<double>(end - first) / fps, 1e-9);
  const auto& start_step = driver.steps[driver.frame_step[first]].out.events;
  EXPECT_TRUE(std::any_of(start_step.begin(), start_step.end(),
                          [](const LiveEvent& e) { return e.event == "started"; }));
  // Three sentences at 175 words per minute: a few seconds.
  EXPECT_GT(finished->duration, 2.0);
  EXPECT_LT(finished->duration, 10.0);

  // The lips move.
  const int jaw = jaw_open();
  float low = 1.0f, high = 0.0f;
  for (std::size_t f = first; f < end; ++f) {
    low = std::min(low, driver.frames[f].face[static_cast<std::size_t>(jaw)]);
    high = std::max(high, driver.frames[f].face[static_cast<std::size_t>(jaw)]);
  }
  EXPECT_GT(high - low, kMinJawRange);

  // Audio: the utterance's, contiguous chunks from its first frame to its last, each sent
  // ahead of (or with) its frame.
  ASSERT_FALSE(driver.audio.empty());
  for (std::size_t k = 0; k < driver.audio.size(); ++k) {
    const LiveAudio& a = driver.audio[k];
    EXPECT_EQ(a.utterance, "hello");
    EXPECT_EQ(a.sample_rate, audio::kInternalSampleRate);
    EXPECT_FALSE(a.pcm.empty());
    EXPECT_LE(driver.steps[driver.audio_step[k]].now, a.time + 1e-9) << "chunk " << k << " late";
    if (k > 0) {
      const LiveAudio& p = driver.audio[k - 1];
      EXPECT_NEAR(p.time + static_cast<double>(p.pcm.size()) / p.sample_rate, a.time,
                  kAudioJoinSeconds)
          << "chunk " << k;
    }
  }
  EXPECT_NEAR(driver.audio.front().time, started->time, 1e-9);
  const LiveAudio& last = driver.audio.back();
  EXPECT_NEAR(last.time + static_cast<double>(last.pcm.size()) / last.sample_rate, finished->time,
              kAudioJoinSeconds);
  // Not silence.
  int loud = 0;
  for (const LiveAudio& a : driver.audio)
    for (std::int16_t s : a.pcm) loud += std::abs(s) > 1000;
  EXPECT_GT(loud, 1000);

  expect_unit_quaternions(driver.frames, session.joint_names().size());
}

// Chunk boundaries: idle chunks (1 s each), an utterance's start and end, its pieces (where its
// audio chunks restart off the 0.1 s grid). The change between frames there is no larger than a
// small factor times the largest change inside a chunk.
TEST_F(LiveSessionTest, ChunksJoinWithoutASeam) {
  LiveSession session(db(), {});
  Driver driver(session);
  driver.run(2.5);
  session.say("a", "Hello, I have three ideas. The first one is simple. The second is not.", true,
              driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("a", "finished"); }, 20.0));
  driver.run(1.0);
  session.say("b", "[emotion:happiness]That is great news! I am so glad.[/emotion]", true,
              driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("b", "finished"); }, 20.0));
  driver.run(2.5);

  const double fps = session.options().fps;
  std::set<std::size_t> boundaries;  // the first frame of a chunk
  for (std::size_t f = 1; f < driver.frames.size(); ++f)
    if (driver.frames[f].utterance != driver.frames[f - 1].utterance) boundaries.insert(f);
  // Pieces: an audio chunk that starts where a shorter one before it ended.
  const std::size_t full = static_cast<std::size_t>(std::lround(0.1 * audio::kInternalSampleRate));
  for (std::size_t k = 1; k < driver.audio.size(); ++k)
    if (driver.audio[k - 1].pcm.size() < full &&
        driver.audio[k - 1].utterance == driver.audio[k].utterance)
      boundaries.insert(static_cast<std::size_t>(std::lround(driver.audio[k].time * fps)));
  // Idle chunks: every second from the start, and from each utterance's end.
  for (std::size_t f = 30; f < driver.span_of("a").first; f += 30) boundaries.insert(f);
  for (std::size_t f = driver.span_of("a").second + 30; f < driver.span_of("b").first; f += 30)
    boundaries.insert(f);
  for (std::size_t f = driver.span_of("b").second + 30; f < driver.frames.size(); f += 30)
    boundaries.insert(f);
  ASSERT_GE(boundaries.size(), 8u);

  double face_seam = 0.0, joint_seam = 0.0, face_within = 0.0, joint_within = 0.0;
  std::size_t face_seam_at = 0, joint_seam_at = 0;
  for (std::size_t f = 1; f < driver.frames.size(); ++f) {
    const double df = face_change(driver.frames[f - 1], driver.frames[f]);
    const double dj = joint_change(driver.frames[f - 1], driver.frames[f]);
    // A seam shows at the boundary frame (the splice blends from it on).
    if (boundaries.count(f)) {
      if (df > face_seam) face_seam = df, face_seam_at = f;
      if (dj > joint_seam) joint_seam = dj, joint_seam_at = f;
    } else {
      face_within = std::max(face_within, df);
      joint_within = std::max(joint_within, dj);
    }
  }
  RecordProperty("face_seam", std::to_string(face_seam));
  RecordProperty("face_within", std::to_string(face_within));
  RecordProperty("joint_seam", std::to_string(joint_seam));
  RecordProperty("joint_within", std::to_string(joint_within));
  EXPECT_GT(face_within, 0.0);
  EXPECT_GT(joint_within, 0.0);
  EXPECT_LE(face_seam, kSeamFactor * face_within) << "at frame " << face_seam_at;
  EXPECT_LE(joint_seam, kSeamFactor * joint_within) << "at frame " << joint_seam_at;

  // And against the motion around each boundary (a few frames each side), which is the
  // sharper test: a jump where the avatar was moving slowly.
  for (std::size_t f : boundaries) {
    if (f < kSeamNeighbourhood || f + kSeamNeighbourhood >= driver.frames.size()) continue;
    double face_around = 0.0, joint_around = 0.0;
    for (std::size_t g = f - kSeamNeighbourhood; g <= f + kSeamNeighbourhood; ++g) {
      if (g == f) continue;
      face_around = std::max(face_around, face_change(driver.frames[g - 1], driver.frames[g]));
      joint_around = std::max(joint_around, joint_change(driver.frames[g - 1], driver.frames[g]));
    }
    EXPECT_LE(face_change(driver.frames[f - 1], driver.frames[f]),
              kSeamFactor * face_around + kFaceSeamFloor)
        << "face seam at frame " << f << " (" << driver.frames[f].utterance << ")";
    EXPECT_LE(joint_change(driver.frames[f - 1], driver.frames[f]),
              kSeamFactor * joint_around + kJointSeamFloor)
        << "joint seam at frame " << f << " (" << driver.frames[f].utterance << ")";
  }
}

TEST_F(LiveSessionTest, InterruptReturnsToIdle) {
  LiveSession session(db(), {});
  Driver driver(session);
  driver.run(0.5);
  session.say("long",
              "This is a long utterance. It has many sentences in it. Each one takes a while to "
              "say. It goes on and on. And then it goes on some more.",
              true, driver.now());
  session.say("next", "And this one waits its turn.", true, driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("long", "started"); }, 10.0));
  driver.run(1.0);
  ASSERT_EQ(driver.frames.back().utterance, "long");
  const std::size_t frames_before = driver.frames.size();
  const std::size_t audio_before = driver.audio.size();
  const std::size_t events_before = driver.events.size();
  const double at = driver.now();
  session.interrupt(at);
  EXPECT_EQ(session.queued(), 0u);
  driver.run(3.0);

  // Interrupted events for both, at the interrupt's time; nothing finishes or starts.
  std::map<std::string, std::vector<std::string>> after;
  for (std::size_t k = events_before; k < driver.events.size(); ++k)
    after[driver.events[k].id].push_back(driver.events[k].event);
  EXPECT_THAT(after["long"], ::testing::ElementsAre("interrupted"));
  EXPECT_THAT(after["next"], ::testing::ElementsAre("interrupted"));
  EXPECT_EQ(after.size(), 2u);
  EXPECT_NEAR(driver.find_event("long", "interrupted")->time, at, 1e-9);
  EXPECT_FALSE(driver.has_event("next", "started"));

  // Idle within a few frames, and from then on.
  std::size_t idle = driver.frames.size();
  for (std::size_t f = frames_before; f < driver.frames.size(); ++f)
    if (driver.frames[f].utterance.empty()) {
      idle = f;
      break;
    }
  EXPECT_LE(idle - frames_before, static_cast<std::size_t>(kFramesToIdle));
  for (std::size_t f = idle; f < driver.frames.size(); ++f)
    EXPECT_EQ(driver.frames[f].utterance, "") << f;
  // No more audio.
  EXPECT_EQ(driver.audio.size(), audio_before);
  expect_unit_quaternions(driver.frames, session.joint_names().size());

  // It blends to idle: no jump larger than the session's largest before the interrupt.
  double face_before = 0.0, joint_before = 0.0, face_after = 0.0, joint_after = 0.0;
  for (std::size_t f = 1; f < driver.frames.size(); ++f) {
    const double df = face_change(driver.frames[f - 1], driver.frames[f]);
    const double dj = joint_change(driver.frames[f - 1], driver.frames[f]);
    if (f < frames_before) {
      face_before = std::max(face_before, df);
      joint_before = std::max(joint_before, dj);
    } else {
      face_after = std::max(face_after, df);
      joint_after = std::max(joint_after, dj);
    }
  }
  EXPECT_LE(face_after, kSeamFactor * face_before);
  EXPECT_LE(joint_after, kSeamFactor * joint_before);

  // And the session speaks again afterwards.
  session.say("again", "Hello again.", true, driver.now());
  EXPECT_TRUE(driver.run_until([&] { return driver.has_event("again", "finished"); }, 10.0));
}

// Documented (protocol.md: "interrupt: the utterance playing and those queued are dropped"):
// every utterance that was queued ends with exactly one of finished, interrupted or failed, also
// one whose animation was already made while the one before it played.
TEST_F(LiveSessionTest, InterruptEndsEveryQueuedUtterance) {
  LiveSession session(db(), {});
  Driver driver(session);
  driver.run(0.3);
  session.say("first", "This sentence plays for a couple of seconds at least.", true, driver.now());
  session.say("second", "This one is made while the first plays.", true, driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("first", "started"); }, 10.0));
  driver.run(0.5);  // "second" is made by now (its chunk follows the first's in the buffer)
  ASSERT_EQ(driver.frames.back().utterance, "first");
  session.interrupt(driver.now());
  driver.run(3.0);
  for (const std::string id : {"first", "second"}) {
    int final_events = 0;
    for (const LiveEvent& e : driver.events)
      if (e.id == id && (e.event == "finished" || e.event == "interrupted" || e.event == "failed"))
        ++final_events;
    EXPECT_EQ(final_events, 1) << id;
  }
  EXPECT_TRUE(driver.has_event("first", "interrupted"));
  EXPECT_TRUE(driver.has_event("second", "interrupted"));
  EXPECT_FALSE(driver.has_event("second", "started"));
}

TEST_F(LiveSessionTest, QueuesUtterancesInOrder) {
  LiveSession session(db(), {});
  Driver driver(session);
  driver.run(0.2);
  session.say("one", "First.", true, driver.now());
  session.say("two", "Second.", true, driver.now());
  session.say("three", "Third.", false, driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("three", "finished"); }, 20.0));
  std::vector<std::string> started;
  for (const LiveEvent& e : driver.events)
    if (e.event == "started") started.push_back(e.id);
  EXPECT_THAT(started, ::testing::ElementsAre("one", "two", "three"));
  // Each finishes before (or as) the next starts.
  EXPECT_LE(driver.find_event("one", "finished")->time, driver.find_event("two", "started")->time);
  EXPECT_LE(driver.find_event("two", "finished")->time, driver.find_event("three", "started")->time);
}

TEST_F(LiveSessionTest, RefusesBadUtterances) {
  LiveSession session(db(), {});
  EXPECT_THAT(test::error_of([&] { session.say("u", std::string(kMaxSayBytes + 1, 'a'), true); }),
              HasSubstr("bytes"));
  EXPECT_THAT(test::error_of([&] { session.say("u", "", true); }), HasSubstr("no words"));
  EXPECT_THAT(test::error_of([&] { session.say("u", "  \n ", false); }), HasSubstr("no words"));
  EXPECT_NE(test::error_of([&] { session.say("u", "[pause 1s]", true); }), "(no error)");
  EXPECT_THAT(test::error_of([&] { session.say("u", "Hello [wave] there.", true); }),
              HasSubstr("[wave]"));
  EXPECT_NE(test::error_of([&] { session.say("u", "An *unbalanced star.", true); }), "(no error)");
  // The same text without markup is fine.
  EXPECT_EQ(test::error_of([&] { session.say("plain", "Hello [wave] there.", false); }), "(no error)");
  // Client audio: empty, too long.
  EXPECT_THAT(test::error_of([&] { session.speak("a", audio::AudioBuffer{{}, 22050}, "", ""); }),
              HasSubstr("no samples"));
  EXPECT_THAT(test::error_of([&] {
                session.speak("a",
                              audio::AudioBuffer{std::vector<float>(static_cast<std::size_t>(
                                                     121 * audio::kInternalSampleRate)),
                                                 audio::kInternalSampleRate},
                              "", "");
              }),
              HasSubstr("longer"));
  // Nothing refused was queued.
  EXPECT_EQ(session.queued(), 1u);
}

TEST_F(LiveSessionTest, RefusesAFullQueue) {
  LiveSession session(db(), {});
  for (std::size_t k = 0; k < kMaxQueuedUtterances; ++k)
    ASSERT_EQ(test::error_of([&] { session.say("u" + std::to_string(k), "Hello.", true); }),
              "(no error)")
        << k;
  EXPECT_EQ(session.queued(), kMaxQueuedUtterances);
  EXPECT_THAT(test::error_of([&] { session.say("u16", "Hello.", true); }), HasSubstr("16"));
  EXPECT_EQ(session.queued(), kMaxQueuedUtterances);
  // 16 queued events, none for the refused one.
  const LiveOutput out = session.take_due(0.0);
  EXPECT_EQ(out.events.size(), kMaxQueuedUtterances);
  for (const LiveEvent& e : out.events) {
    EXPECT_EQ(e.event, "queued");
    EXPECT_NE(e.id, "u16");
  }
}

TEST_F(LiveSessionTest, RefusesBadOptions) {
  LiveOptions fps;
  fps.fps = 0.0;
  EXPECT_THAT(test::error_of([&] { LiveSession s(db(), fps); }), HasSubstr("fps"));
  LiveOptions lookahead;
  lookahead.lookahead = 5.0;
  EXPECT_THAT(test::error_of([&] { LiveSession s(db(), lookahead); }), HasSubstr("lookahead"));
}

ClientSkeleton client_from(const motion::Skeleton& skeleton) {
  ClientSkeleton client;
  client.skeleton = skeleton;
  client.rest = skeleton.rest_pose();  // translations = offsets, identity rotations
  return client;
}

TEST_F(LiveSessionTest, RefusesAClientSkeletonWithoutHumanoidBones) {
  motion::Skeleton bones;
  bones.add_joint({.name = "Root"});
  bones.add_joint({.name = "Thing", .parent = 0, .offset = {0, 0.5, 0}});
  LiveOptions options;
  options.skeleton = std::make_shared<ClientSkeleton>(client_from(bones));
  EXPECT_NE(test::error_of([&] { LiveSession s(db(), options); }), "(no error)");

  // Nor one that lacks a single required bone (the head).
  motion::Skeleton full = motion::default_skeleton();
  motion::Skeleton headless;
  std::vector<int> index(static_cast<std::size_t>(full.size()), -1);  // in headless; -1: left out
  const int head = full.index_of("Head");
  for (int j = 0; j < full.size(); ++j) {
    motion::Joint joint = full.joint(j);
    if (j == head) continue;
    if (joint.parent >= 0) {
      joint.parent = index[static_cast<std::size_t>(joint.parent)];
      if (joint.parent < 0) continue;  // below the head
    }
    index[static_cast<std::size_t>(j)] = headless.add_joint(joint);
  }
  ASSERT_LT(headless.size(), full.size());
  options.skeleton = std::make_shared<ClientSkeleton>(client_from(headless));
  EXPECT_THAT(test::error_of([&] { LiveSession s(db(), options); }), HasSubstr("skeleton"));
}

TEST_F(LiveSessionTest, AnimatesAClientSkeleton) {
  const motion::Skeleton skeleton = motion::default_skeleton(1.6);
  LiveOptions options;
  options.skeleton = std::make_shared<ClientSkeleton>(client_from(skeleton));
  LiveSession session(db(), options);
  const auto joints = static_cast<std::size_t>(skeleton.size());
  ASSERT_EQ(session.joint_names().size(), joints);
  for (int j = 0; j < skeleton.size(); ++j) {
    EXPECT_EQ(session.joint_names()[static_cast<std::size_t>(j)], skeleton.joint(j).name);
    EXPECT_EQ(session.joint_parents()[static_cast<std::size_t>(j)], skeleton.joint(j).parent);
    EXPECT_NEAR(session.joint_offsets()[static_cast<std::size_t>(j)][1], skeleton.joint(j).offset.y(),
                1e-6);
  }
  Driver driver(session);
  driver.run(0.5);
  session.say("u", "Hello there, nice to meet you.", true, driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("u", "finished"); }, 10.0));
  expect_unit_quaternions(driver.frames, joints);
  // The body moves, and the root is at about the hips' height.
  double moved = 0.0;
  for (std::size_t f = 1; f < driver.frames.size(); ++f)
    moved = std::max(moved, joint_change(driver.frames[f - 1], driver.frames[f]));
  EXPECT_GT(moved, 0.0);
  const double hips = skeleton.joint(skeleton.index_of("Hips")).offset.y();
  EXPECT_NEAR(driver.frames.back().root[1], hips, 0.25 * hips);
}

TEST_F(LiveSessionTest, AFailingUtteranceIsReportedAndIdlingGoesOn) {
  LiveOptions options;
  options.language = "xx-nonexistent";
  LiveSession session(db(), options);
  Driver driver(session);
  driver.run(0.5);
  session.say("bad", "Hello there.", true, driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("bad", "failed"); }, 5.0));
  driver.run(2.0);
  const LiveEvent* failed = driver.find_event("bad", "failed");
  ASSERT_NE(failed, nullptr);
  EXPECT_FALSE(failed->message.empty());
  EXPECT_FALSE(driver.has_event("bad", "started"));
  EXPECT_FALSE(driver.has_event("bad", "finished"));
  // Idle frames all along (the driver checks there is one every step).
  EXPECT_GE(driver.frames.size(), 75u);
  for (const LiveFrame& f : driver.frames) EXPECT_EQ(f.utterance, "") << f.index;
  EXPECT_TRUE(driver.audio.empty());
  for (const LiveEvent& e : driver.events) EXPECT_EQ(e.id, "bad") << e.event;
}

TEST_F(LiveSessionTest, OtherFrameRates) {
  for (double fps : {24.0, 60.0}) {
    LiveOptions options;
    options.fps = fps;
    LiveSession session(db(), options);
    Driver driver(session);
    driver.run(0.3);
    session.say("u", "One two three.", true, driver.now());
    ASSERT_TRUE(driver.run_until([&] { return driver.has_event("u", "finished"); }, 10.0)) << fps;
    const auto [first, end] = driver.span_of("u");
    ASSERT_LT(first, end);
    const LiveEvent* finished = driver.find_event("u", "finished");
    EXPECT_NEAR(finished->duration, static_cast<double>(end - first) / fps, 1e-9);
    ASSERT_FALSE(driver.audio.empty());
    const LiveAudio& last = driver.audio.back();
    EXPECT_NEAR(last.time + static_cast<double>(last.pcm.size()) / last.sample_rate, finished->time,
                kAudioJoinSeconds);
  }
}

TEST_F(LiveSessionTest, ReadyMessageDescribesTheSession) {
  LiveSession session(db(), {});
  const nlohmann::json m = nlohmann::json::parse(ready_json(session, "7"));
  EXPECT_EQ(m.at("type"), "ready");
  EXPECT_EQ(m.at("protocol"), kProtocolVersion);
  EXPECT_EQ(m.at("session"), "7");
  EXPECT_EQ(m.at("fps"), 30.0);
  EXPECT_EQ(m.at("sample_rate"), audio::kInternalSampleRate);
  ASSERT_EQ(m.at("blendshapes").size(), 52u);
  for (int k = 0; k < 52; ++k)
    EXPECT_EQ(m["blendshapes"][static_cast<std::size_t>(k)],
              face::name(static_cast<face::BlendShape>(k)));
  EXPECT_EQ(m.at("head"), nlohmann::json({"HeadYaw", "HeadPitch", "HeadRoll", "LeftEyeYaw",
                                          "LeftEyePitch", "LeftEyeRoll", "RightEyeYaw",
                                          "RightEyePitch", "RightEyeRoll"}));
  EXPECT_EQ(m.at("joints"), nlohmann::json(session.joint_names()));
  EXPECT_EQ(m.at("parents"), nlohmann::json(session.joint_parents()));
  const nlohmann::json& limits = m.at("limits");
  EXPECT_EQ(limits.at("message_bytes"), 1 << 20);
  EXPECT_EQ(limits.at("say_bytes"), 10000);
  EXPECT_EQ(limits.at("queued_utterances"), 16);
  EXPECT_EQ(limits.at("client_audio_seconds"), 120.0);
  EXPECT_EQ(limits.at("unsent_bytes"), 4 << 20);
  EXPECT_EQ(limits.at("open_timeout_seconds"), 10.0);
}

TEST_F(LiveSessionTest, DrivesTheAvatarsMorphTargets) {
  // ARKit names (any case) drive their channel; unknown names are listed unmapped.
  LiveOptions options;
  options.morph_targets = {"JawOpen", "eyeBlinkLeft", "notAShape"};
  LiveSession session(db(), options);
  EXPECT_THAT(session.driven_targets(), ::testing::ElementsAre("JawOpen", "eyeBlinkLeft"));
  EXPECT_THAT(session.unmapped_targets(), ::testing::ElementsAre("notAShape"));
  Driver driver(session);
  driver.run(0.3);
  session.say("u", "Hello there, how are you?", true, driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("u", "finished"); }, 10.0));
  const auto jaw = static_cast<std::size_t>(jaw_open());
  const auto blink = static_cast<std::size_t>(face::index(face::BlendShape::eyeBlinkLeft));
  for (const LiveFrame& f : driver.frames) {
    ASSERT_EQ(f.targets.size(), 2u) << f.index;
    EXPECT_FLOAT_EQ(f.targets[0], f.face[jaw]) << f.index;
    EXPECT_FLOAT_EQ(f.targets[1], f.face[blink]) << f.index;
  }
  const nlohmann::json ready = nlohmann::json::parse(ready_json(session, "1"));
  EXPECT_EQ(ready.at("targets"), nlohmann::json({"JawOpen", "eyeBlinkLeft"}));
  EXPECT_EQ(ready.at("unmapped_targets"), nlohmann::json({"notAShape"}));

  // Visemes (an avatar without ARKit channels): combinations, in [0, 1], moving with speech.
  LiveOptions visemes;
  visemes.morph_targets = {"viseme_sil", "viseme_aa", "viseme_PP", "viseme_O", "viseme_E"};
  LiveSession spoken(db(), visemes);
  // viseme_sil is the rest shape: never driven.
  EXPECT_THAT(spoken.driven_targets(),
              ::testing::ElementsAre("viseme_aa", "viseme_PP", "viseme_O", "viseme_E"));
  EXPECT_THAT(spoken.unmapped_targets(), ::testing::ElementsAre("viseme_sil"));
  Driver viseme_driver(spoken);
  viseme_driver.run(0.3);
  spoken.say("u", "Hello there, how are you? Open your mouth wide.", true, viseme_driver.now());
  ASSERT_TRUE(viseme_driver.run_until([&] { return viseme_driver.has_event("u", "finished"); }, 10.0));
  float aa_low = 1.0f, aa_high = 0.0f;
  for (const LiveFrame& f : viseme_driver.frames) {
    ASSERT_EQ(f.targets.size(), 4u);
    for (float w : f.targets) ASSERT_TRUE(w >= 0.0f && w <= 1.0f) << f.index;
    if (f.utterance == "u") {
      aa_low = std::min(aa_low, f.targets[0]);
      aa_high = std::max(aa_high, f.targets[0]);
    }
  }
  EXPECT_GT(aa_high - aa_low, kMinJawRange);
  // Without morph targets, frames carry none.
  LiveSession plain(db(), {});
  Driver plain_driver(plain);
  plain_driver.run(0.2);
  EXPECT_TRUE(plain_driver.frames.back().targets.empty());
}

// The client's own speech: TTS audio stands in for a recording.
audio::AudioBuffer speech_of(const std::string& text) {
  pipeline::AnalyzeRequest request;
  request.text = text;
  return pipeline::analyze(request).speech.audio;
}

TEST_F(LiveSessionTest, SpeaksTheClientsAudio) {
  const audio::AudioBuffer recording = speech_of("Hello there, this is my own voice.");
  LiveSession session(db(), {});
  Driver driver(session);
  driver.run(0.3);
  session.speak("mine", recording, "Hello there, this is my own voice.", "en-us", driver.now());
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("mine", "finished"); }, 10.0));
  const LiveEvent* finished = driver.find_event("mine", "finished");
  EXPECT_NEAR(finished->duration, recording.duration(), 2.0 / session.options().fps);
  const auto [first, end] = driver.span_of("mine");
  float low = 1.0f, high = 0.0f;
  for (std::size_t f = first; f < end; ++f) {
    low = std::min(low, driver.frames[f].face[static_cast<std::size_t>(jaw_open())]);
    high = std::max(high, driver.frames[f].face[static_cast<std::size_t>(jaw_open())]);
  }
  EXPECT_GT(high - low, kMinJawRange);
  expect_unit_quaternions(driver.frames, session.joint_names().size());
}

TEST_F(LiveSessionTest, StreamsArrivingSpeechAsOneUtterance) {
  const audio::AudioBuffer a = speech_of("Hello there.");
  const audio::AudioBuffer b = speech_of("This came a little later.");
  LiveSession session(db(), {});
  Driver driver(session);
  driver.run(0.3);
  session.stream_audio("live", a, "en-us", false, driver.now());
  EXPECT_EQ(session.queued(), 1u);
  driver.run(0.5);
  session.stream_audio("live", b, "en-us", false, driver.now());
  session.stream_audio("live", audio::AudioBuffer{}, "en-us", true, driver.now());  // the end
  ASSERT_TRUE(driver.run_until([&] { return driver.has_event("live", "finished"); }, 15.0));
  driver.run(0.5);
  std::vector<std::string> kinds;
  for (const LiveEvent& e : driver.events) kinds.push_back(e.event);
  EXPECT_THAT(kinds, ::testing::ElementsAre("queued", "started", "finished"));
  // One run of frames long enough for both pieces.
  const auto [first, end] = driver.span_of("live");
  ASSERT_LT(end, driver.frames.size());
  for (std::size_t f = end; f < driver.frames.size(); ++f) EXPECT_EQ(driver.frames[f].utterance, "");
  EXPECT_GE(static_cast<double>(end - first) / session.options().fps,
            a.duration() + b.duration() - 2.0 / session.options().fps);
  // Too long a piece is refused.
  EXPECT_THAT(test::error_of([&] {
                session.stream_audio("x",
                                     audio::AudioBuffer{std::vector<float>(static_cast<std::size_t>(
                                                            121 * audio::kInternalSampleRate)),
                                                        audio::kInternalSampleRate},
                                     "", false);
              }),
              HasSubstr("longer"));
}

}  // namespace
}  // namespace orate::server
