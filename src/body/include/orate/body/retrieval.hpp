// Retrieval: the path through the motion graph that follows the text's meaning and the speech's
// rhythm (issue 4, item 5).
//
//   using namespace orate::body;
//   MotionDatabase db = load_motion_database("gestures.omdb");
//   RetrievalInput input;
//   input.duration_seconds = 12.4;
//   input.cues = {{orate::text::SemanticKind::thanks, /*stroke_time=*/3.1, /*first_word=*/7,
//                  /*word_count=*/2}};
//   input.onset_envelope = envelope;  // per frame at db.frame_rate, e.g. from audio::Features
//   RetrievalOptions options;
//   options.seed = 7;                 // another seed: another valid plan
//   RetrievalPlan plan = retrieve_motion(db, input, options);
//   for (const PlannedNode& p : plan.nodes) play(p.node, p.start_seconds, p.end_seconds, p.warp);
//
// Method (docs/motion-db.md, "Retrieval"): a Viterbi search over (node, slot end frame). A slot
// plays one node time-warped by one of `warp_steps` factors in [min_warp, max_warp]; consecutive
// slots are joined only by graph edges (a take's consecutive nodes are edges of cost 0); the
// first slot may start up to max_lead_seconds before the speech (its node picked up mid-way), or,
// continuing a previous plan (start_node), starts at 0 on an edge out of that plan's last node. The
// path minimises C = lambda_t * sum C_t + sum C_p, where C_t is the edge cost divided by the
// database's sigma, and C_p is lambda_s * C_s for a slot holding semantic cues (C_s: a node
// strokes once, anchored on the cue of its kind that costs least; each cue of its kind costs the
// stroke's mismatch in units of stroke_tolerance_seconds, or kMissedCueCost when further off than
// that tolerance; a cue the slot's node does not perform costs kMissedCueCost, except a fallback
// cue in a semantic node's slot, which costs nothing) and
// lambda_r * C_r * slot seconds, added to every slot (a slot holding cues keeps its stroke
// anchored on its cue). C_r in [0, 1] mixes these terms, over the node's
// motion-strength curve and the envelope, both resampled to kRhythmBins bins over the slot:
// shape (1 - correlation) / 2; level, the RMS difference of the node's curve relative to the
// database's moving strength (the mean over its frames above a tenth of the 95th percentile) and
// the envelope relative to the speech's sounding mean (over kLevelScale, capped at 1), weighted
// level_weight against shape; stillness, the share of the slot's sounding bins in which the node
// stands, still_weight of those two; and, with onsets, beat_weight
// of (1 - mean over the node's strength peaks of exp(-d^2 / 2 beat_sigma^2)), d from the warped
// peak to the nearest onset. In a silent slot C_r is silent_slot_cost: the node's mean strength
// above a calm floor, relative to the nodes' mean strength times kIdleScale (capped at 1), so
// silence gets calm motion. The plan
// also lists the speech's pauses (the envelope below kSilenceFraction of its mean for at least
// min_pause_seconds), less each gesture's way to its stroke, where synthesis calms the motion.
// A seed adds Gumbel noise (scaled by `temperature`) to every candidate slot's cost: the same
// seed gives the same plan, another seed another near-optimal one. The body module does not
// depend on audio: the caller computes the envelope (onset strength with accents) itself.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "orate/body/motion_database.hpp"
#include "orate/text/tags.hpp"

namespace orate::body {

// Bins both curves are resampled to before the rhythm correlation.
inline constexpr int kRhythmBins = 16;
// Level cost: an RMS difference of this much between a node's relative strength and the slot's
// relative envelope costs 1.
inline constexpr double kLevelScale = 1.5;
// C_s of a cue in a slot whose node performs another kind, or whose stroke lies further off than
// stroke_tolerance_seconds (per cue): worse than a rough join, so cues are missed only when they
// crowd each other.
inline constexpr double kMissedCueCost = 10.0;
// C_s of a semantic node in a slot with no cue of its kind (a gesture nobody asked for).
inline constexpr double kUnrequestedGestureCost = 2.0;
// C_s added to a semantic node repeating the variant of the last gesture of its kind, played
// within repeat_seconds: three strokes a tolerance off, less than a missed cue.
inline constexpr double kRepeatedVariantCost = 3.0;
// Cost per fully trimmed slot when the last node runs past the speech's end (prorated).
inline constexpr double kOverrunCost = 1.0;
// A slot is silent when its envelope's mean is below this fraction of the whole envelope's mean.
inline constexpr double kSilenceFraction = 0.2;
// C_r of a node in a silent slot: its mean strength over this many times the nodes' mean
// strength, capped at 1 (1.5: a node of average strength costs 2/3 of a second of mismatch per
// second; the database's strongest one used to set the scale, and let strong motion through
// pauses for a third of that).
inline constexpr double kIdleScale = 1.5;
// In a silent slot a node costs only its mean strength above this fraction of the database's
// moving strength: calm motion does for a pause as well as standing does, so a short pause
// need not go to an idle pose, which stands on into the speech after it (issue 18).
inline constexpr double kCalmStrengthFraction = 0.3;
// A frame moves, for the moving strength, when its strength is at least this fraction of the
// database's 95th-percentile frame.
inline constexpr double kStillStrengthFraction = 0.1;
// The envelope may differ from round(duration * frame_rate) by this many frames (rounding).
inline constexpr int kEnvelopeLengthSlackFrames = 2;

// One semantic tag of the text with the time of its stroke in the speech.
struct SemanticCue {
  text::SemanticKind kind = text::SemanticKind::emphasis;
  double stroke_time = 0.0;  // seconds from the speech's start: the keyword's stressed syllable
  std::size_t first_word = 0, word_count = 1;  // the words it spans (carried into the plan)
};

struct RetrievalInput {
  double duration_seconds = 0.0;  // > 0
  std::vector<SemanticCue> cues;  // any order; stroke times within [0, duration]
  // Onset envelope of the speech, one value per frame at the database frame rate (>= 0, any
  // scale). Empty: no rhythm information (every slot counts as silent).
  std::vector<float> onset_envelope;
  // Speech onset times (seconds, within [0, duration], any order) that the motion's strokes
  // should land on. Empty: rhythm from the envelope alone.
  std::vector<double> onsets;
};

struct RetrievalOptions {
  // Weight of the transition cost (edge cost / sigma); [0, 100]. Default 2 (1 let joins over
  // edges above sigma reach 1.7x the in-clip jerk on ZEGGS + Bandai: benchmarks.md).
  double lambda_t = 2.0;
  // Weight of the semantic cost; [0, 100]. Default 2 (as lambda_t: a stroke one tolerance off
  // weighs as much as a just-acceptable join).
  double lambda_s = 2.0;
  // Weight of the rhythm cost; [0, 100]. Default 4.5.
  double lambda_r = 4.5;
  // Seed of the Gumbel noise; any value. Default 0.
  std::uint64_t seed = 0;
  // Diversity temperature: scale of the (centred) Gumbel noise added to each candidate slot's
  // cost; [0, 10]. 0: the optimum, whatever the seed. Default 0.1.
  double temperature = 0.1;
  // Time-warp bounds: slot duration / node duration; min_warp in [0.5, 1], max_warp in [1, 2].
  // Defaults 0.8 and 1.25.
  double min_warp = 0.8;
  double max_warp = 1.25;
  // Warp factors tried per node, geometrically spaced over [min_warp, max_warp] (1: only 1.0);
  // [1, 32]. Default 5.
  int warp_steps = 5;
  // Stroke-time mismatch that costs 1 (C_s is linear in the mismatch up to it; a stroke further
  // off misses its cue, as semantic coverage counts it); (0, 10] s. Default 0.3.
  double stroke_tolerance_seconds = 0.3;
  // Share of the rhythm cost that is stroke alignment (the node's strength peaks, warped into
  // the slot, against the speech onsets) rather than envelope correlation; [0, 1]. Used only
  // with onsets. Default 0.3.
  double beat_weight = 0.3;
  // Share of the remaining (envelope) rhythm cost that is level matching (the node's strength
  // curve relative to the nodes' mean against the slot's envelope relative to the speech's
  // sounding mean, RMS difference over the bins) rather than shape correlation; [0, 1].
  // Default 0.9.
  double level_weight = 0.9;
  // Share of the envelope rhythm cost that is stillness while the voice sounds: of the slot's
  // bins where the envelope is above the silence level, the share in which the node stands
  // (its strength under 0.15 of the database's strength while moving); [0, 1]. Default 0.5.
  double still_weight = 0.5;
  // A semantic gesture of the same variant (gesture_variant) as the last gesture of its kind on
  // the best path into its slot, when that one played within this many seconds before, costs
  // kRepeatedVariantCost more: a kind repeated soon takes another of the database's gestures for
  // it where it has one; [0, 60] (0: off). Default 10.
  double repeat_seconds = 10.0;
  // Width of the stroke-alignment kernel exp(-d^2 / 2 sigma^2), d the distance of a stroke to
  // the nearest onset; (0, 1] s. Default 0.1.
  double beat_sigma_seconds = 0.1;
  // Largest move of a node's stroke onto its cue or the nearest onset by the stroke anchor
  // (PlannedNode::stroke_seconds); [0, 0.5] s (0: uniform warps only). Default 0.15.
  double max_stroke_shift_seconds = 0.15;
  // Shortest pause listed in the plan (RetrievalPlan::pauses); [0, 10] s. Default 0.25.
  double min_pause_seconds = 0.25;
  // How long before the speech the first node may have begun; [0, 2] s. The performance picks
  // that node up mid-way, so a gesture for the first word (a stroke some 0.5 s after its
  // preparation starts) is already under way when the word comes. Default 0.5.
  double max_lead_seconds = 0.5;
  // Continuation (streaming phrase by phrase): the database node that the last slot of the
  // previous plan played. When set, the first slot starts at 0 (no lead: max_lead_seconds is not
  // used) and holds a node that follows start_node over a graph edge (a take's next node
  // included), that edge's cost counted as at any join (lambda_t * cost / sigma, in the first
  // slot's transition_cost and the total). If no edge leaves start_node, or no path through the
  // graph from its exits covers the speech, the first slot holds any node (still from 0; a
  // warning). A node outside the database is an orate::Error. nullopt (the default): a plan of
  // its own.
  std::optional<int> start_node;
};

// A pause of the speech: [start_seconds, end_seconds).
struct Pause {
  double start_seconds = 0.0, end_seconds = 0.0;
};

// One slot of the plan: a database node played time-warped over [start_seconds, end_seconds).
struct PlannedNode {
  int node = 0;
  double start_seconds = 0.0, end_seconds = 0.0;  // in the speech (the first may start before it)
  // Slot duration / node duration (> 1: slowed down), within the options' bounds.
  double warp = 1.0;
  // Node frames played from the node's first frame (for a first node begun before the speech,
  // those before it included): all of them, except for a last node trimmed at the speech's end
  // (or a speech shorter than any node).
  int node_frames = 0;
  // Unweighted costs: the edge into this node / sigma (0 for the first, unless it continues
  // RetrievalOptions::start_node: the edge from that node), semantic C_s, rhythm
  // C_r in [0, 1] (the search weighs it by the slot's seconds).
  double transition_cost = 0.0, semantic_cost = 0.0, rhythm_cost = 0.0;
  // The cue (index into RetrievalInput::cues) this node performs, if any.
  std::optional<std::size_t> cue;
  // Stroke anchor: the node's stroke frame plays at this time (seconds in the speech) rather
  // than where the uniform warp puts it, moved at most max_stroke_shift_seconds onto the cue's
  // time or the nearest speech onset; the time map is then piecewise linear through (node frame
  // 0, start), (stroke frame, stroke_seconds), (last frame, where the uniform warp ends it), each
  // piece's warp within [min_warp / kAnchorWarpSlack, max_warp * kAnchorWarpSlack]. nullopt: the
  // uniform warp throughout.
  std::optional<double> stroke_seconds;
};

// How far an anchored piece's warp may leave the options' warp bounds (a factor).
inline constexpr double kAnchorWarpSlack = 1.2;

// Speech time (seconds) at which node frame `frame` (fractional, node-local, at the database
// frame rate) of a planned node plays, following its stroke anchor; and the inverse: the node
// time (seconds from the node's first frame) played at speech time t.
double planned_time(const MotionDatabase& db, const PlannedNode& p, double frame);
double node_time_at(const MotionDatabase& db, const PlannedNode& p, double t);

struct RetrievalPlan {
  // Contiguous up to duration_seconds, from 0 or, for a first node picked up mid-way, from up to
  // max_lead_seconds before it (start_seconds < 0: its frames before the speech are not played).
  std::vector<PlannedNode> nodes;
  double duration_seconds = 0.0;
  double total_cost = 0.0;  // C of the chosen path (weighted, without the noise)
  // Cues whose kind the database lacks (or SemanticKind::clip): retrieved as beat gestures.
  std::vector<std::size_t> fallback_cues;
  // The speech's pauses, in time order: stretches of at least min_pause_seconds where the
  // envelope stays below kSilenceFraction of its mean (all of the speech when it is silent; none
  // without an envelope), less the stretch from the start of each slot that performs a cue to
  // its stroke (a gesture prepared in the silence before its word is meant motion). Synthesis
  // calms the motion there.
  std::vector<Pause> pauses;
  // The speech's envelope the plan was made for, at the database's frame rate from time 0 of
  // the plan (RetrievalInput::onset_envelope); synthesis scales the beats' excursion by it
  // (SynthesisOptions::loudness_gain). Empty: no scaling.
  std::vector<float> loudness;
};

// Which gesture a take performs, from its source path: the file's stem without a trailing
// "_<digits>" (the take's number) and then a trailing "_brisk" (the library's quick form), so
// "you_point_2.bvh", "you_point_brisk_1.bvh" and "sub/you_point_1.bvh" are all "you_point" and
// mocap takes numbered "bow_001.bvh", "bow_002.bvh" one gesture "bow".
std::string gesture_variant(std::string_view source);

// The strength of the database's motion while it moves: the mean over its nodes' frames above
// kStillStrengthFraction of the 95th-percentile frame (leg lengths per second; 0 for a database
// without frames). The rhythm cost's level term relates node strength to it.
double moving_strength(const MotionDatabase& db);

// C_r of a node of `mean_strength` in a silent slot: its strength above kCalmStrengthFraction x
// `moving` (the database's moving strength), over kIdleScale x `average` (the nodes' mean
// strength), capped at 1; 0 when `average` is not positive.
double silent_slot_cost(double mean_strength, double average, double moving);

// Throws orate::Error on a database without nodes, a non-positive duration, a cue outside the
// speech, an envelope of the wrong length or with negative / non-finite values, an option out
// of range, or a start_node outside the database. A cue whose kind the database lacks falls back
// to a beat node (orate::log::warn).
RetrievalPlan retrieve_motion(const MotionDatabase& db, const RetrievalInput& input,
                              const RetrievalOptions& options = {});

}  // namespace orate::body
