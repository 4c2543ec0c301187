// One live session; see live_session.hpp.
#include "orate/server/live_session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/server/phrases.hpp"
#include "orate/text/markup.hpp"

namespace orate::server {
namespace {

std::size_t u(std::int64_t i) { return static_cast<std::size_t>(i); }
double d(std::int64_t i) { return static_cast<double>(i); }

// Audio goes out in pieces of this length, each `lookahead` ahead of its time.
constexpr double kAudioPieceSeconds = 0.1;

std::int16_t to_pcm(float sample) {
  return static_cast<std::int16_t>(std::lround(std::clamp(sample, -1.0f, 1.0f) * 32767.0f));
}

// 1 at the splice, easing to 0 at its end (a smoothstep).
float splice_weight(int frame, int frames) {
  if (frame >= frames) return 0.0f;
  const float x = static_cast<float>(frame) / static_cast<float>(frames);
  return 1.0f - x * x * (3.0f - 2.0f * x);
}

// Quaternion x y z w helpers for the splice.
Eigen::Quaternionf quat(const std::array<float, 4>& q) { return {q[3], q[0], q[1], q[2]}; }
std::array<float, 4> array(const Eigen::Quaternionf& q) { return {q.x(), q.y(), q.z(), q.w()}; }

}  // namespace

struct LiveSession::Job {
  enum class Kind { piece, idle } kind = Kind::idle;
  std::uint64_t generation = 0;
  std::uint64_t chunk = 0;
  std::int64_t start = 0;   // planned first frame
  bool first_piece = false;
  std::string utterance;
  std::string text;
  bool markup = true;
  std::shared_ptr<const audio::AudioBuffer> audio;  // client speech (shared, not copied)
  std::string language;
  std::optional<Slot> before, before2;  // frames start - 1 and start - 2 (filled by work())
};

struct LiveSession::Chunk {
  std::vector<Slot> slots;
  std::vector<std::int16_t> audio;  // at kInternalSampleRate, slots.size() / fps long
  std::string error;
  double seconds = 0.0;  // time taken to make it
};

LiveSession::LiveSession(const body::MotionDatabase& db, LiveOptions options)
    : db_(db), options_(std::move(options)) {
  if (!(options_.fps > 0.0 && options_.fps <= 120.0)) fail("live: fps must be in (0, 120]");
  if (!(options_.lookahead >= 0.1 && options_.lookahead <= 2.0))
    fail("live: lookahead must be in [0.1, 2] seconds");
  const motion::BoneMap db_bones = motion::map_bones(db_.skeleton, "the motion database");
  const motion::Skeleton* out = &db_.skeleton;
  if (options_.skeleton) {
    const ClientSkeleton& client = *options_.skeleton;
    const motion::BoneMap bones = motion::map_bones(client.skeleton, "the avatar's skeleton");
    retargeter_.emplace(motion::prepare_humanoid(db_.skeleton, db_bones, db_.skeleton.rest_pose()),
                        motion::prepare_humanoid(client.skeleton, bones, client.rest));
    out = &client.skeleton;
    hips_ = bones.require(motion::Bone::hips);
  } else {
    hips_ = db_bones.require(motion::Bone::hips);
  }
  if (!options_.morph_targets.empty()) {
    avatar::Avatar names;  // only what face_mapping reads: the targets' names
    names.meshes.emplace_back().target_names = options_.morph_targets;
    mapping_ = avatar::face_mapping(names);
  }
  for (const motion::Joint& joint : out->joints()) {
    joint_names_.push_back(joint.name);
    joint_parents_.push_back(joint.parent);
    joint_offsets_.push_back({static_cast<float>(joint.offset.x()), static_cast<float>(joint.offset.y()),
                              static_cast<float>(joint.offset.z())});
  }
}

LiveSession::~LiveSession() = default;

std::vector<std::string> LiveSession::driven_targets() const {
  std::vector<std::string> names;
  for (const avatar::TargetDrive& drive : mapping_.targets) names.push_back(drive.target);
  return names;
}

void LiveSession::say(const std::string& id, const std::string& text, bool markup, double now) {
  if (text.size() > kMaxSayBytes)
    fail("say: the text is {} bytes; at most {}", text.size(), kMaxSayBytes);
  // Parse the whole text now, so bad markup or an empty text is refused at once.
  const text::Markup parsed = markup ? text::parse_markup(text, "say") : text::plain_text(text);
  if (parsed.text.find_first_not_of(" \t\r\n") == std::string::npos)
    fail("say: the text has no words to speak");
  Utterance utterance;
  utterance.id = id;
  for (std::string& piece : split_utterance(text, markup))
    utterance.pieces.push_back({std::move(piece), markup, nullptr, ""});
  std::lock_guard lock(mutex_);
  enqueue(std::move(utterance), "say", now);
}

void LiveSession::enqueue(Utterance utterance, std::string_view what, double now) {
  if (queue_.size() >= kMaxQueuedUtterances)
    fail("{}: {} utterances are already waiting", what, kMaxQueuedUtterances);
  events_.push_back({utterance.id, "queued", now, 0.0, ""});
  queue_.push_back(std::move(utterance));
}

void LiveSession::speak(const std::string& id, audio::AudioBuffer audio,
                        const std::string& transcript, const std::string& language, double now) {
  if (audio.samples.empty()) fail("audio: the utterance has no samples");
  if (audio.duration() > kMaxClientAudioSeconds)
    fail("audio: the utterance is longer than {} s", kMaxClientAudioSeconds);
  if (transcript.size() > kMaxSayBytes)
    fail("audio: the transcript is longer than {} bytes", kMaxSayBytes);
  std::lock_guard lock(mutex_);
  Utterance utterance;
  utterance.id = id;
  utterance.pieces.push_back(
      {transcript, false, std::make_shared<const audio::AudioBuffer>(std::move(audio)), language});
  enqueue(std::move(utterance), "audio", now);
}

void LiveSession::stream_audio(const std::string& id, audio::AudioBuffer piece,
                               const std::string& language, bool last, double now) {
  if (piece.samples.empty() && !last) return;
  if (piece.duration() > kMaxClientAudioSeconds)
    fail("audio: a piece is longer than {} s", kMaxClientAudioSeconds);
  std::lock_guard lock(mutex_);
  Utterance* open = active_ && active_->id == id && active_->open ? &*active_ : nullptr;
  for (Utterance& queued : queue_)
    if (queued.id == id && queued.open) open = &queued;
  if (!open) {
    if (piece.samples.empty()) return;  // an empty last piece of nothing
    Utterance utterance;
    utterance.id = id;
    utterance.open = true;
    enqueue(std::move(utterance), "audio", now);
    open = &queue_.back();
  }
  if (!piece.samples.empty())
    open->pieces.push_back(
        {"", false, std::make_shared<const audio::AudioBuffer>(std::move(piece)), language});
  open->open = !last;
}

void LiveSession::interrupt(double now) {
  std::lock_guard lock(mutex_);
  ++generation_;
  // Every utterance not yet finished: playing, made ahead, being made, queued; each once.
  std::vector<std::string> ended;
  auto end_one = [&](const std::string& id) {
    if (!id.empty() && std::find(ended.begin(), ended.end(), id) == ended.end()) ended.push_back(id);
  };
  end_one(playing_);
  for (std::int64_t i = next_index_; const Slot* s = slot(i); ++i) end_one(s->frame.utterance);
  if (active_) end_one(active_->id);
  for (const Utterance& queued : queue_) end_one(queued.id);
  for (const std::string& id : ended) events_.push_back({id, "interrupted", now, 0.0, ""});
  queue_.clear();
  active_.reset();
  playing_.clear();
  // Keep the next two frames (the idle chunk continues from them), drop the rest.
  const std::int64_t cut = next_index_ + 2;
  const std::int64_t end = end_index();
  if (end > cut) buffer_.resize(u(cut - buffer_first_));
  for (Slot& s : buffer_) s.frame.utterance.clear();
  std::erase_if(audio_, [&](const LiveAudio& a) { return a.time >= now; });
}

const LiveSession::Slot* LiveSession::slot(std::int64_t index) const {
  if (index < buffer_first_ || index >= end_index()) return nullptr;
  return &buffer_[u(index - buffer_first_)];
}

std::int64_t LiveSession::end_index() const {
  return buffer_first_ + static_cast<std::int64_t>(buffer_.size());
}

std::optional<LiveSession::Job> LiveSession::plan_job(double now) const {
  const double fps = options_.fps;
  const std::int64_t end = end_index();
  const double buffered = d(end) / fps - now;  // seconds of frames ahead of the clock
  Job job;
  job.generation = generation_;
  job.chunk = chunks_;
  job.start = end;
  // The piece to make next: the active utterance's, else (when it is done) the next one's.
  const Utterance* from = nullptr;
  if (active_ && !active_->pieces.empty()) {
    from = &*active_;
  } else if ((!active_ || !active_->open) && !queue_.empty() && !queue_.front().pieces.empty()) {
    from = &queue_.front();
    job.first_piece = true;
  }
  const Slot* last = slot(end - 1);
  const bool after_idle = job.first_piece || !last || !last->speech;
  if (from && !piece_busy_ &&
      (after_idle || buffered <= std::max(1.0, options_.lookahead + 4.0 * piece_seconds_))) {
    const Piece& piece = from->pieces.front();
    job.kind = Job::Kind::piece;
    job.utterance = from->id;
    job.text = piece.text;
    job.markup = piece.markup;
    job.audio = piece.audio;
    job.language = piece.language;
    if (after_idle) {
      // Start as soon as it can be ready (replacing idle frames: the running estimate of a
      // piece's synthesis time ahead; when it takes longer it starts at the next frame to send,
      // blended on), but not before speech still playing.
      const auto ready = static_cast<std::int64_t>(std::ceil((now + piece_seconds_) * fps));
      job.start = std::clamp<std::int64_t>(ready, std::max(next_index_, buffer_first_ + 2), end);
      for (std::int64_t i = end - 1; i >= job.start; --i)
        if (const Slot* s = slot(i); s && s->speech) {
          job.start = i + 1;
          break;
        }
    }
  } else {
    // Idle, also while a piece is being made (so the frames never run out): within the
    // utterance when its speech has begun (the speaker paused, or the next piece is late).
    if (idle_busy_ || buffered > options_.lookahead) return std::nullopt;
    job.kind = Job::Kind::idle;
    if (active_ && last && last->frame.utterance == active_->id) job.utterance = active_->id;
  }
  return job;
}

bool LiveSession::wants_work(double now) const { return work_deadline(now).has_value(); }

std::optional<double> LiveSession::work_deadline(double now) const {
  std::lock_guard lock(mutex_);
  const std::optional<Job> job = plan_job(now);
  if (!job) return std::nullopt;
  if (job->first_piece) return now;
  return d(end_index()) / options_.fps;
}

LiveSession::Chunk LiveSession::make_chunk(const Job& job) const {
  const auto began = std::chrono::steady_clock::now();
  Chunk chunk;
  const double fps = options_.fps;
  pipeline::AnimateRequest request;
  request.analyze.features.fps = fps;
  // Pieces follow each other at once: no silence before or after their words.
  request.analyze.lead_seconds = request.analyze.tail_seconds = 0.0;
  pipeline::Analysis analysis;
  face::FaceTrack lips;
  if (job.kind == Job::Kind::piece) {
    request.analyze.text = job.text;
    request.analyze.markup = job.markup;
    request.analyze.language = job.language.empty() ? options_.language : job.language;
    request.analyze.tts = options_.tts;
    if (job.audio) {
      request.analyze.audio = *job.audio;
      request.analyze.text_name = "the transcript";
      request.analyze.markup = false;
    } else {
      request.analyze.text_name = "say";
    }
    analysis = pipeline::analyze(request.analyze);
    lips = pipeline::animate_lips(analysis, request);
  } else {
    // Idle: a second of silence.
    analysis.source = pipeline::SpeechSource::audio_only;
    analysis.speech.language = options_.language.empty() ? "en-us" : options_.language;
    analysis.speech.audio.samples.assign(
        static_cast<std::size_t>(kIdleChunkSeconds * audio::kInternalSampleRate), 0.0f);
    analysis.features = audio::extract_features(analysis.speech.audio, request.analyze.features);
    lips = face::FaceTrack::neutral(fps, analysis.features.frame_count);
  }
  const std::uint64_t variation = options_.seed * 1000003u + job.chunk;
  pipeline::BodyOptions body_options;
  // Pieces run on into each other: the body starts at rest in the session's first chunk only
  // (the others continue) and never settles to rest at a piece's end.
  body_options.synthesis.end_at_rest = false;
  body_options.retrieval.seed = variation;
  if (job.before && job.before->node >= 0) body_options.retrieval.start_node = job.before->node;
  if (job.before && job.before2)
    body_options.continuation = body::SynthesisContinuation{job.before->body, job.before2->body};
  const pipeline::BodyPerformance body = pipeline::animate_body(analysis, db_, body_options);
  pipeline::FaceOptions face_options;
  face_options.seed = variation;
  const pipeline::FacePerformance face = pipeline::animate_face(analysis, lips, &body, face_options);

  // The chunk's frames: its duration at the frame rate (the features' last frame, at the very
  // end, is the next chunk's first).
  const int frames = std::max(1, face.face.frame_count - 1);
  chunk.slots.resize(static_cast<std::size_t>(frames));
  std::size_t plan = 0;
  for (int f = 0; f < frames; ++f) {
    Slot& s = chunk.slots[static_cast<std::size_t>(f)];
    s.frame.utterance = job.utterance;
    s.speech = job.kind == Job::Kind::piece;
    for (int c = 0; c < face::kBlendShapeCount; ++c)
      s.frame.face[static_cast<std::size_t>(c)] =
          face.face.weights[static_cast<std::size_t>(f) * face::kBlendShapeCount + c];
    if (face.face.has_rotations())
      for (int r = 0; r < face::kRotationCount; ++r)
        s.frame.head[static_cast<std::size_t>(r)] =
            face.face.rotations[static_cast<std::size_t>(f) * face::kRotationCount + r];
    s.body = body.clip.frames[static_cast<std::size_t>(std::min(f, body.clip.frame_count() - 1))];
    const double t = f / fps;
    while (plan + 1 < body.plan.nodes.size() && body.plan.nodes[plan].end_seconds <= t) ++plan;
    s.node = body.plan.nodes.empty() ? -1 : body.plan.nodes[plan].node;
    const motion::Pose out = retargeter_ ? retargeter_->retarget(s.body) : s.body;
    s.frame.joints.resize(out.rotations.size());
    for (std::size_t j = 0; j < out.rotations.size(); ++j)
      s.frame.joints[j] = array(out.rotations[j].cast<float>().normalized());
    const motion::Vec3& root = out.translations[static_cast<std::size_t>(hips_)];
    s.frame.root = {static_cast<float>(root.x()), static_cast<float>(root.y()),
                    static_cast<float>(root.z())};
  }
  if (job.kind == Job::Kind::piece) {
    const auto samples = static_cast<std::size_t>(
        std::lround(frames / fps * analysis.speech.audio.sample_rate));
    const std::vector<float>& source = analysis.speech.audio.samples;
    chunk.audio.resize(samples, 0);
    for (std::size_t i = 0; i < samples && i < source.size(); ++i) chunk.audio[i] = to_pcm(source[i]);
  }
  chunk.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return chunk;
}

void LiveSession::commit(const Job& job, Chunk chunk) {
  const double fps = options_.fps;
  if (job.kind == Job::Kind::piece)
    piece_seconds_ = 0.7 * piece_seconds_ + 0.3 * std::min(chunk.seconds, 1.0);
  const std::int64_t end = end_index();
  // Idle made while a piece came in before it is stale.
  if (job.kind == Job::Kind::idle && job.start != end) return;
  // Too late for its planned frame: it starts at the next one to send (a splice blends it on).
  const std::int64_t start = std::clamp(job.start, next_index_, end);
  buffer_.resize(u(start - buffer_first_));
  if (buffer_.empty()) buffer_first_ = start;

  // Blend the chunk onto the frame before it: the difference between that frame's motion carried
  // on one step and the chunk's first frame, fading out over kSpliceSeconds.
  const Slot* before = slot(start - 1);
  const Slot* before2 = slot(start - 2);
  if (before && !chunk.slots.empty()) {
    const LiveFrame& a = before->frame;
    const LiveFrame* b = before2 ? &before2->frame : &a;
    const LiveFrame first = chunk.slots.front().frame;
    const int frames = std::max(1, static_cast<int>(std::lround(kSpliceSeconds * fps)));
    std::vector<Eigen::Quaternionf> delta(first.joints.size());
    for (std::size_t j = 0; j < first.joints.size() && j < a.joints.size(); ++j) {
      const Eigen::Quaternionf qa = quat(a.joints[j]), qb = quat(b->joints[j]);
      const Eigen::Quaternionf carried = ((qa * qb.conjugate()) * qa).normalized();
      delta[j] = (carried * quat(first.joints[j]).conjugate()).normalized();
    }
    for (int f = 0; f < frames && f < static_cast<int>(chunk.slots.size()); ++f) {
      const float w = splice_weight(f, frames);
      LiveFrame& out = chunk.slots[static_cast<std::size_t>(f)].frame;
      for (std::size_t k = 0; k < out.face.size(); ++k)
        out.face[k] = std::clamp(
            out.face[k] + w * (2.0f * a.face[k] - b->face[k] - first.face[k]), 0.0f, 1.0f);
      for (std::size_t k = 0; k < out.head.size(); ++k)
        out.head[k] += w * (2.0f * a.head[k] - b->head[k] - first.head[k]);
      for (std::size_t k = 0; k < 3; ++k)
        out.root[k] += w * (2.0f * a.root[k] - b->root[k] - first.root[k]);
      for (std::size_t j = 0; j < out.joints.size() && j < delta.size(); ++j)
        out.joints[j] = array((Eigen::Quaternionf::Identity().slerp(w, delta[j]) *
                               quat(out.joints[j])).normalized());
    }
  }
  for (std::size_t f = 0; f < chunk.slots.size(); ++f) {
    LiveFrame& frame = chunk.slots[f].frame;
    frame.targets.clear();
    for (const avatar::TargetDrive& drive : mapping_.targets)
      frame.targets.push_back(drive.evaluate(frame.face));
    chunk.slots[f].frame.index = start + static_cast<std::int64_t>(f);
    buffer_.push_back(std::move(chunk.slots[f]));
  }
  // Audio: in pieces, from the chunk's first frame.
  const double t0 = d(start) / fps;
  const auto piece = static_cast<std::size_t>(kAudioPieceSeconds * audio::kInternalSampleRate);
  for (std::size_t i = 0; i < chunk.audio.size(); i += piece) {
    LiveAudio a;
    a.utterance = job.utterance;
    a.time = t0 + static_cast<double>(i) / audio::kInternalSampleRate;
    a.pcm.assign(chunk.audio.begin() + static_cast<std::ptrdiff_t>(i),
                 chunk.audio.begin() + static_cast<std::ptrdiff_t>(std::min(i + piece, chunk.audio.size())));
    audio_.push_back(std::move(a));
  }
  ++chunks_;
}

void LiveSession::work(double now) {
  std::optional<Job> job;
  {
    std::lock_guard lock(mutex_);
    job = plan_job(now);
    if (!job) return;
    (job->kind == Job::Kind::piece ? piece_busy_ : idle_busy_) = true;
    if (const Slot* s = slot(job->start - 1)) job->before = *s;
    if (const Slot* s = slot(job->start - 2)) job->before2 = *s;
    // The utterance becomes the active one as its first piece is made.
    if (job->first_piece) {
      active_ = std::move(queue_.front());
      queue_.pop_front();
    }
    if (job->kind == Job::Kind::piece) active_->pieces.pop_front();
  }
  Chunk chunk;
  std::string error;
  try {
    chunk = make_chunk(*job);
  } catch (const std::exception& e) {
    error = e.what();
  }
  std::lock_guard lock(mutex_);
  (job->kind == Job::Kind::piece ? piece_busy_ : idle_busy_) = false;
  if (job->generation != generation_) return;  // interrupted meanwhile
  if (!error.empty() && job->audio && active_ && active_->id == job->utterance &&
      (active_->open || !active_->pieces.empty())) {
    // One piece of arriving speech that cannot be analysed: skipped, the utterance goes on.
    log::warn("live: a piece of utterance '{}' was skipped: {}", job->utterance, error);
    return;
  }
  if (!error.empty()) {
    log::warn("live: utterance '{}' failed: {}", job->utterance, error);
    events_.push_back({job->utterance, "failed", now, 0.0, error});
    if (active_ && active_->id == job->utterance) active_.reset();
    return;
  }
  commit(*job, std::move(chunk));
  if (active_ && active_->pieces.empty() && !active_->open) active_.reset();
}

LiveOutput LiveSession::take_due(double now) {
  std::lock_guard lock(mutex_);
  LiveOutput out;
  const double fps = options_.fps;
  out.events = std::move(events_);
  events_.clear();
  while (!audio_.empty() && audio_.front().time <= now + options_.lookahead) {
    out.audio.push_back(std::move(audio_.front()));
    audio_.pop_front();
  }
  while (const Slot* s = slot(next_index_)) {
    if (d(next_index_) / fps > now + 1e-9) break;
    if (s->frame.utterance != playing_) {
      if (!playing_.empty())
        out.events.push_back({playing_, "finished", d(next_index_) / fps,
                              d(next_index_ - playing_since_) / fps, ""});
      if (!s->frame.utterance.empty()) {
        out.events.push_back({s->frame.utterance, "started", d(next_index_) / fps, 0.0, ""});
        playing_since_ = next_index_;
      }
      playing_ = s->frame.utterance;
    }
    out.frames.push_back(s->frame);
    ++next_index_;
  }
  while (buffer_first_ < next_index_ - 2 && !buffer_.empty()) {
    buffer_.pop_front();
    ++buffer_first_;
  }
  return out;
}

std::size_t LiveSession::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

std::int64_t LiveSession::frames_sent() const {
  std::lock_guard lock(mutex_);
  return next_index_;
}

}  // namespace orate::server
