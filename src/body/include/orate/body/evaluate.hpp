// Body evaluation metrics (issue 4, item 8): rhythm alignment with the speech, semantic coverage,
// transition roughness, foot skating and diversity. Definitions: docs/body-eval.md.
//
//   using namespace orate::body;
//   motion::Clip clip = motion::read_bvh("speech.bvh");
//   motion::BoneMap bones = motion::map_bones(clip.skeleton);
//   SpeechRhythm speech;                      // from audio::Features, computed by the caller
//   speech.onsets = features.onsets;          // seconds
//   speech.envelope = features.rms;           // one value per audio frame
//   speech.envelope_rate = features.fps;
//   speech.duration = audio.duration();
//   BodyEvalOptions options;                  // units_per_metre 0: guessed from the leg length
//   RhythmScores rhythm = rhythm_alignment(clip, bones, speech, options);
//   std::printf("strokes on onsets: %.3f (z %.2f)\n", rhythm.maxima.score, rhythm.maxima.z_score);
//   FootSkating skating = foot_skating(clip, bones, options);        // cm/s
//   RoughnessScores rough = transition_roughness(clip, bones, join_times(db, plan), options);
//   SemanticCoverage covered = semantic_coverage(input.cues, performed_gestures(db, plan),
//   options); DiversityScores apart = diversity(clip, other_seed_clip, bones, options);
//
// The body module does not depend on audio: speech enters as plain vectors. Every function
// throws orate::Error naming the input and what is wrong (empty or too short clips, lengths that
// do not match, non-finite values, options out of range).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "orate/body/motion_database.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/motion/skeleton.hpp"
#include "orate/text/tags.hpp"

namespace orate::body {

// The speech the motion is judged against.
struct SpeechRhythm {
  std::vector<double> onsets;   // seconds, within [0, duration], any order
  std::vector<float> envelope;  // energy or onset envelope, one value per frame (finite, any scale)
  double envelope_rate = 30.0;  // envelope frames per second, > 0; frame i is at i / rate
  double duration = 0.0;        // seconds, > 0; must match the clip's within duration_tolerance
};

struct BodyEvalOptions {
  // The clip's up direction (any length, normalised). Default +Y.
  motion::Vec3 up = motion::Vec3::UnitY();
  // Clip length units per metre; 0: guessed from the leg length (guess_units_per_metre).
  // Otherwise (0, 10000]. Default 0.
  double units_per_metre = 0.0;

  // Rhythm. Moving average applied to motion strength (and to the resampled envelope), seconds;
  // [0, 1] (0: none). Default 0.1.
  double smooth_seconds = 0.1;
  // A beat is the extreme value of smoothed strength within +-beat_window_seconds; [0, 1].
  // Default 0.1.
  double beat_window_seconds = 0.1;
  // ... whose prominence is at least this times the standard deviation of smoothed strength over
  // the clip; [0, 10]. Default 0.3 (docs/body-eval.md: what it keeps on the ZEGGS take).
  double min_prominence = 0.3;
  // Sigma of the Gaussian beat-alignment kernel, seconds; (0, 1]. Default 0.1.
  double beat_sigma_seconds = 0.1;
  // Circular shifts of the onsets for the z-score: every shift_step_seconds from
  // min_shift_seconds to duration - min_shift_seconds. Step (0, 10], default 0.1; minimum shift
  // (0, 60], default 1. The speech must last at least 2 * min_shift + 2 * shift_step.
  double shift_step_seconds = 0.1;
  double min_shift_seconds = 1.0;
  // Envelope correlation: lags tried, one clip frame apart, within +-max_lag_seconds; [0, 2].
  // Default 0.3.
  double max_lag_seconds = 0.3;
  // Largest accepted |clip duration - speech duration|, seconds; [0, 60]. Default 0.5.
  double duration_tolerance_seconds = 0.5;

  // Semantic coverage: a gesture covers a tag of its kind when its stroke is within this many
  // seconds of the tag's; (0, 10]. Default 0.3.
  double stroke_tolerance_seconds = 0.3;

  // Roughness: frames within +-join_window_frames of a join are "at the join"; frames farther
  // than join_window_frames + 2 (the jerk stencil's reach) from every join are "inside clips".
  // [0, 30]. Default 2.
  int join_window_frames = 2;
  // Percentile of inside-clip jerk the join peak is divided by; [50, 100]. Default 99.
  double jerk_percentile = 99.0;

  // Foot skating: a foot is in contact when within this many metres of the floor; (0, 1].
  // Default 0.03.
  double contact_height_metres = 0.03;

  // Stillness while speaking: a frame is still when both wrists move slower than this relative
  // to the hips, cm/s; (0, 100]. Default 2. The speech is speaking where its envelope is above
  // voice_fraction of its 95th percentile, (0, 1], default 0.1, pauses shorter than
  // speaking_gap_seconds, [0, 5], default 0.5, included.
  double still_speed_cm_per_s = 2.0;
  double voice_fraction = 0.1;
  double speaking_gap_seconds = 0.5;
  // A still stretch longer than this (seconds, (0, 60], default 2) counts as frozen.
  double frozen_seconds = 2.0;

  // Beats must be strokes: the salient joints must travel at least this far (cm, the farthest
  // any one of them gets from where it was at the beat's preceding minimum, within the stroke,
  // in heading space), [0, 100], default 2 ...
  double min_stroke_cm = 2.0;
  // ... and at least this share of the motion's own range (the 95th percentile over the salient
  // joints of their 5-95th percentile extent in heading space), [0, 1], default 0.05. Without
  // these, the wiggles of a still pose with noise score as strokes (docs/body-eval.md).
  double min_stroke_range_fraction = 0.05;

  // Start and end at rest: still for this long, seconds, (0, 5], default 0.1, with the higher
  // wrist below this share of the way from the hips to the neck, [0, 2], default 0.5.
  double rest_seconds = 0.1;
  double rest_height = 0.5;
};

// One beat alignment: motion beats (maxima or minima of motion strength) against the onsets.
struct BeatAlignment {
  std::vector<double> beat_times;  // seconds, ascending
  // Mean over the motion beats of exp(-d^2 / (2 sigma^2)), d the distance to the nearest onset
  // (0 when there is no beat).
  double score = 0.0;
  // The other direction (BEAT's and Bailando's code): mean over the onsets of the same kernel
  // with d the distance to the nearest motion beat.
  double score_over_onsets = 0.0;
  // `score` against the circularly shifted onsets: mean, standard deviation, and
  // z = (score - shifted_mean) / shifted_std (0 when shifted_std is 0).
  double shifted_mean = 0.0;
  double shifted_std = 0.0;
  double z_score = 0.0;
  int shifts = 0;
};

struct RhythmScores {
  BeatAlignment maxima;  // strokes: local maxima of motion strength
  BeatAlignment minima;  // holds: local minima (BEAT's motion beats)
  // Pearson correlation of smoothed motion strength and the smoothed envelope at lag 0, and the
  // best over lags in +-max_lag_seconds with that lag (positive: the motion follows the speech).
  double envelope_correlation_at_zero = 0.0;
  double envelope_correlation = 0.0;
  double best_lag_seconds = 0.0;
  int motion_beats = 0;  // maxima.beat_times.size()
  int speech_onsets = 0;
};

// A gesture performed in the output: its kind and its stroke time (seconds).
struct PerformedGesture {
  text::SemanticKind kind = text::SemanticKind::emphasis;
  double stroke_time = 0.0;
};

struct SemanticCoverage {
  double fraction = 1.0;  // covered / tags; 1 when there are no tags
  int tags = 0;
  int covered = 0;
  std::vector<bool> tag_covered;  // per tag, in input order
};

struct RoughnessScores {
  // Largest jerk at any join over the inside-clip percentile (~1: joins no rougher than clips).
  double roughness = 0.0;
  double mean_join_ratio = 0.0;         // mean over joins of each join's peak / the percentile
  std::vector<double> join_ratios;      // per join, in input order
  double inside_percentile_jerk = 0.0;  // leg lengths / s^3
  double peak_join_jerk = 0.0;          // leg lengths / s^3
  int joins = 0;
};

struct FootSkating {
  double mean_speed_cm_per_s = 0.0;  // over all contact frames of both feet (0 when none)
  double p95_speed_cm_per_s = 0.0;
  double contact_fraction = 0.0;  // contact frames / (2 * (frames - 1))
  int contact_frames = 0;
  double floor_height_cm = 0.0;  // along `up`, from the world origin
};

// Stretches of speaking in which the hands stay still: the frozen look of an avatar that stops
// gesturing while it talks.
struct StillWhileSpeaking {
  double speaking_seconds = 0.0;   // frames speaking / fps
  double still_fraction = 0.0;     // of the speaking frames, the share that are still
  double longest_seconds = 0.0;    // the longest run of frames both speaking and still
  double longest_start = 0.0;      // where it begins, seconds
  int frozen_stretches = 0;        // runs longer than frozen_seconds
};

// How fast the arm joints turn (issue 18: snaps). Per joint, its orientation relative to the hips
// (so the whole body turning does not count) at each frame; speed = the angle it turns from one
// frame to the next, acceleration = the change of its angular velocity vector from one frame to
// the next. Both in degrees per frame at 30 fps whatever the clip's rate (deg/s / 30 and
// deg/s^2 / 900), the unit of the smoothness bars.
struct JointGroupTurning {
  std::string group;                 // "shoulder", "upper_arm", "forearm", "hand"
  double max_speed = 0.0;            // deg per 30 fps frame
  double p999_speed = 0.0;           // its 99.9th percentile over the group's frames and joints
  double max_speed_time = 0.0;       // seconds: the frame where the maximum is reached
  std::string max_speed_joint;       // and the joint's name
  double max_acceleration = 0.0;     // deg per 30 fps frame, per frame
  double p999_acceleration = 0.0;
  double max_acceleration_time = 0.0;
  std::string max_acceleration_joint;
};

struct AngularMotion {
  std::vector<JointGroupTurning> groups;  // shoulder, upper_arm, forearm, hand (both sides)
  // The largest over the groups.
  double max_speed = 0.0;
  double max_acceleration = 0.0;
};

// At rest at the start and end: the hands still and low. `start_still_seconds`: how long from
// frame 0 both wrists stay under the still speed (relative to the hips); `start_hand_height`: the
// higher wrist at frame 0, as a share of the way from the hips to the neck (0 at the hips, 1 at
// the neck); the same at the end, counted back from the last frame.
struct RestAtEnds {
  double start_still_seconds = 0.0;
  double start_hand_height = 0.0;
  double end_still_seconds = 0.0;
  double end_hand_height = 0.0;
  bool starts_at_rest = false;  // still for at least rest_seconds, hands below rest_height
  bool ends_at_rest = false;
};

struct DiversityScores {
  double mean_distance_cm = 0.0;
  double mean_distance_leg_lengths = 0.0;
};

// The plain beat-alignment score: mean over `beats` of exp(-d^2 / (2 sigma^2)), d the distance to
// the nearest of `targets` (0 when `beats` is empty; throws when targets is empty or sigma <= 0).
double beat_alignment_score(std::span<const double> beats, std::span<const double> targets,
                            double sigma);

// Motion strength (heading space, per leg length, motion::motion_strength) smoothed with
// smooth_seconds: the curve the rhythm metrics find beats on.
std::vector<double> smoothed_motion_strength(const motion::Clip& clip, const motion::BoneMap& bones,
                                             const BodyEvalOptions& options = {});

// Frames of the beats of `curve` (maxima, or minima with `minima`): extreme within the beat
// window, prominent enough (see BodyEvalOptions); never the first or last frame.
std::vector<int> find_beats(std::span<const double> curve, double frame_rate, bool minima,
                            const BodyEvalOptions& options = {});

RhythmScores rhythm_alignment(const motion::Clip& clip, const motion::BoneMap& bones,
                              const SpeechRhythm& speech, const BodyEvalOptions& options = {});

// Semantic gestures of a plan in the output: per planned node with a kind whose stroke frame is
// among the frames played, stroke time = start + stroke_frame / db.frame_rate * warp.
std::vector<PerformedGesture> performed_gestures(const MotionDatabase& db,
                                                 const RetrievalPlan& plan);

// Times of the plan's transitions, in order: the start of every planned node after the first
// except those that continue the previous node's take where it stopped (consecutive nodes of a
// take played in full are one stretch of motion, not a join), and the end of every pause inside
// the speech (where synthesis blends the calmed motion back into the retrieved one).
std::vector<double> join_times(const MotionDatabase& db, const RetrievalPlan& plan);

SemanticCoverage semantic_coverage(std::span<const SemanticCue> tags,
                                   std::span<const PerformedGesture> gestures,
                                   const BodyEvalOptions& options = {});

// Joins are times in seconds within (0, clip duration); none gives an all-zero result.
RoughnessScores transition_roughness(const motion::Clip& clip, const motion::BoneMap& bones,
                                     std::span<const double> joins,
                                     const BodyEvalOptions& options = {});

FootSkating foot_skating(const motion::Clip& clip, const motion::BoneMap& bones,
                         const BodyEvalOptions& options = {});

StillWhileSpeaking still_while_speaking(const motion::Clip& clip, const motion::BoneMap& bones,
                                        const SpeechRhythm& speech,
                                        const BodyEvalOptions& options = {});

// Turning speed and acceleration of the arm joints (JointGroupTurning). Needs the arm bones
// (shoulders optional: a skeleton without them has no shoulder group).
AngularMotion angular_motion(const motion::Clip& clip, const motion::BoneMap& bones,
                             const BodyEvalOptions& options = {});

RestAtEnds rest_at_ends(const motion::Clip& clip, const motion::BoneMap& bones,
                        const BodyEvalOptions& options = {});

// Two clips of the same skeleton (same joint names) and frame count, e.g. two seeds.
DiversityScores diversity(const motion::Clip& a, const motion::Clip& b,
                          const motion::BoneMap& bones, const BodyEvalOptions& options = {});

// Units per metre from the leg length (hip to ankle, motion::leg_length): within [0.3, 2]
// metres (1), within [30, 200] centimetres (100); anything else throws, asking for an explicit
// unit.
double guess_units_per_metre(const motion::Skeleton& skeleton, const motion::BoneMap& bones);

}  // namespace orate::body
