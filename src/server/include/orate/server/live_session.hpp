// One live session: utterances in, a never-ending stream of animation frames (and speech audio)
// out, produced chunk by chunk with the offline pipeline's stages (docs/protocol.md, "Live
// synthesis"). No networking here: server.cpp drives it, tests drive it directly.
//
//   orate::server::LiveSession session(orate::pipeline::default_motion_database(), {});
//   session.say("u1", "Hello, I have three ideas.", true);
//   for (double now = 0.0; now < 5.0; now += 1.0 / 30.0) {
//     while (session.wants_work(now)) session.work(now);  // a worker thread, in the server
//     orate::server::LiveOutput out = session.take_due(now);
//     // out.events, out.audio (sent ahead of its frames), out.frames (time <= now)
//   }
//
// Chunks: an utterance is cut into pieces (phrases.hpp); each is analysed (TTS or alignment,
// features), its lips, body and face animated, as pipeline::animate does, and appended to the
// session's timeline; the next piece is prepared while this one plays (a lookahead of at most one
// piece). Between utterances idle chunks (1 s of silence: idle body motion, blinks and gaze)
// keep the avatar alive. Every chunk's body search starts from the database node playing at its
// first frame's predecessor and its synthesis continues that frame's motion (root aligned,
// inertialized), so chunks join without a seam; face, head and a late chunk's body are blended
// onto the frame before over kSpliceSeconds. An utterance's first piece replaces the idle frames
// from the first frame it can make in time (the time of the last few pieces' synthesis ahead of
// the clock).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/avatar/face_mapping.hpp"
#include "orate/body/motion_database.hpp"
#include "orate/face/arkit.hpp"
#include "orate/motion/retarget.hpp"
#include "orate/speech/tts.hpp"

namespace orate::server {

// The avatar's skeleton a client animates (protocol.md, "Skeleton"): joints parent-first, each
// with its local rest translation (offset) and rotation.
struct ClientSkeleton {
  motion::Skeleton skeleton;
  motion::Pose rest;
};

struct LiveOptions {
  double fps = 30.0;                 // (0, 120]
  std::string language;              // espeak code; empty: detected from each text
  speech::TtsOptions tts;            // engine, voice, rate (its language is `language`)
  std::uint64_t seed = 0;            // body and face variation
  double lookahead = 0.5;            // seconds of frames kept ready ahead of the clock; [0.1, 2]
  std::shared_ptr<const ClientSkeleton> skeleton;  // null: the database's skeleton
  // The avatar's morph target names: frames then also carry each driven one's weight, mapped
  // from the ARKit weights as the offline path maps them (avatar/face_mapping.hpp: ARKit names,
  // Oculus visemes, VRM expressions).
  std::vector<std::string> morph_targets;
};

inline constexpr double kIdleChunkSeconds = 1.0;
inline constexpr double kSpliceSeconds = 0.25;
inline constexpr std::size_t kMaxQueuedUtterances = 16;
inline constexpr std::size_t kMaxSayBytes = 10000;
inline constexpr double kMaxClientAudioSeconds = 120.0;

struct LiveFrame {
  std::int64_t index = 0;  // time = index / fps
  std::array<float, face::kBlendShapeCount> face{};
  std::array<float, face::kRotationCount> head{};
  std::array<float, 3> root{};                // the hips' local translation
  std::vector<std::array<float, 4>> joints;   // local rotations, x y z w
  std::vector<float> targets;                 // per LiveSession::driven_targets()
  std::string utterance;                      // empty: idle
};

struct LiveAudio {
  std::string utterance;
  double time = 0.0;  // session time of the first sample
  int sample_rate = audio::kInternalSampleRate;
  std::vector<std::int16_t> pcm;
};

struct LiveEvent {
  std::string id;
  std::string event;  // queued, started, finished, interrupted, failed
  double time = 0.0;
  double duration = 0.0;  // finished: seconds spoken
  std::string message;    // failed
};

struct LiveOutput {
  std::vector<LiveEvent> events;  // in order, before the frames they precede
  std::vector<LiveAudio> audio;
  std::vector<LiveFrame> frames;
};

class LiveSession {
 public:
  // `db` must outlive the session. Throws orate::Error on options out of range or a client
  // skeleton without the humanoid bones retargeting needs.
  LiveSession(const body::MotionDatabase& db, LiveOptions options);
  ~LiveSession();
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  const LiveOptions& options() const { return options_; }
  // The joints of frames[].joints: names and parent indices.
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  const std::vector<int>& joint_parents() const { return joint_parents_; }
  // Of LiveOptions::morph_targets, those the face drives (frames[].targets), and the others.
  std::vector<std::string> driven_targets() const;
  const std::vector<std::string>& unmapped_targets() const { return mapping_.unmapped; }
  // Their rest translations (the database skeleton's units, or the client skeleton's).
  const std::vector<std::array<float, 3>>& joint_offsets() const { return joint_offsets_; }

  // Queues an utterance (an event "queued" at `now`). Throws orate::Error for text over
  // kMaxSayBytes, markup errors, more than kMaxQueuedUtterances waiting, audio over
  // kMaxClientAudioSeconds or empty.
  void say(const std::string& id, const std::string& text, bool markup, double now = 0.0);
  void speak(const std::string& id, audio::AudioBuffer audio, const std::string& transcript,
             const std::string& language, double now = 0.0);
  // Speech that is still arriving, one piece at a time (cut at its pauses: find_pause_cut):
  // the first piece of `id` queues the utterance, later ones join it until `last`. While the
  // next piece has not come the avatar idles within the utterance; a piece that comes after
  // such idle frames replaces them from the first frame it can be ready by.
  void stream_audio(const std::string& id, audio::AudioBuffer piece, const std::string& language,
                    bool last, double now = 0.0);
  // Stops the utterance playing and drops the queued ones ("interrupted" events); the avatar
  // blends to idle from the frame after the next.
  void interrupt(double now);

  // Whether a chunk should be made now (nothing is being made).
  bool wants_work(double now) const;
  // When the next chunk is needed (session time): `now` for an utterance's first piece, else the
  // end of the frames made so far; nullopt when none is wanted. The server's workers make the
  // most urgent session's chunk first.
  std::optional<double> work_deadline(double now) const;
  // Makes one chunk (tens of milliseconds for a sentence): the most urgent piece, or idle frames
  // when they are running out (also while another thread makes a piece: at most two calls at
  // once, a piece and idle). Synthesis errors fail the utterance ("failed" event), never throw.
  void work(double now);

  // The events, audio (up to `lookahead` ahead) and frames (time <= now) due at `now`.
  LiveOutput take_due(double now);

  std::int64_t frames_sent() const;   // the index of the next frame take_due returns
  std::size_t queued() const;         // utterances waiting (not the one being spoken)

 private:
  struct Slot {
    LiveFrame frame;
    motion::Pose body;  // on the database skeleton, for the next chunk's continuation
    int node = -1;      // the database node playing
    bool speech = false;  // made from a piece (not idle)
  };
  struct Piece {
    std::string text;  // the text to say, or the transcript of `audio` (may be empty)
    bool markup = true;
    std::shared_ptr<const audio::AudioBuffer> audio;
    std::string language;
  };
  struct Utterance {
    std::string id;
    std::deque<Piece> pieces;  // still to make
    bool open = false;         // more pieces are coming (stream_audio)
  };
  struct Chunk;
  struct Job;

  void enqueue(Utterance utterance, std::string_view what, double now);
  std::int64_t end_index() const;                  // one past the last frame made; mutex_ held
  std::optional<Job> plan_job(double now) const;  // with mutex_ held
  Chunk make_chunk(const Job& job) const;        // no lock
  void commit(const Job& job, Chunk chunk);     // with mutex_ held
  const Slot* slot(std::int64_t index) const;   // with mutex_ held

  const body::MotionDatabase& db_;
  LiveOptions options_;
  std::vector<std::string> joint_names_;
  std::vector<int> joint_parents_;
  std::vector<std::array<float, 3>> joint_offsets_;
  std::optional<motion::Retargeter> retargeter_;
  avatar::FaceMapping mapping_;
  int hips_ = 0;  // in the output skeleton

  mutable std::mutex mutex_;
  std::deque<Slot> buffer_;        // frames [buffer_first_, end_index_): the last sent kept
  std::int64_t buffer_first_ = 0;
  std::int64_t next_index_ = 0;    // the next frame to send
  std::deque<Utterance> queue_;
  std::optional<Utterance> active_;  // pieces still to make
  std::deque<LiveAudio> audio_;      // not yet sent, in time order
  std::vector<LiveEvent> events_;
  std::string playing_;              // the utterance of the last frame sent
  std::uint64_t generation_ = 0;     // bumped by interrupt: work begun before is dropped
  bool piece_busy_ = false, idle_busy_ = false;  // being made (one of each at a time)
  std::uint64_t chunks_ = 0;
  double piece_seconds_ = 0.05;      // running estimate of a piece's synthesis time
  std::int64_t playing_since_ = 0;   // the first frame of playing_
};

}  // namespace orate::server
