// Synthesis: a retrieval plan played as one clip on the database skeleton (issue 4, item 6).
//
//   using namespace orate::body;
//   MotionDatabase db = load_motion_database("gestures.omdb");
//   RetrievalPlan plan = retrieve_motion(db, input);
//   SynthesisOptions options;
//   options.frame_rate = 60.0;         // default (0): the database's frame rate
//   options.blend_seconds = 0.3;       // the join's blend window
//   orate::motion::Clip clip = synthesize_motion(db, plan, options);
//   orate::motion::write_bvh("speech.bvh", clip);
//
// Method (docs/motion-db.md, "Synthesis"):
// - Time warp: output frame f of slot [start, end) plays the node at node time
//   (f / frame_rate - start) / warp (poses interpolated between the node's frames).
// - Root alignment: each node after the first is moved on the ground plane and turned about the up
//   axis (its roots' translation and rotation) so that its first frame's heading frame (hips on the
//   ground, facing) coincides with the previous output frame's; so is the first node when the clip
//   continues a previous one (SynthesisContinuation), with the blend below from its last frames.
// - Blend (inertialization): at a join the difference between the previous node's motion
//   extrapolated one frame (its last per-frame step repeated) and the next node's first frame
//   (per joint: local rotation as a quaternion log, and translation), with the difference of
//   their per-frame steps as its rate, is added to the next node and decays to zero over
//   blend_seconds by the quintic whose value, rate and acceleration vanish at the window's end:
//   poses, the root and their velocities stay continuous.
// - Foot locking: a foot is in contact from a frame where it lies within contact_height (leg
//   lengths) of the floor (the lower of the feet's 5th-percentile heights) and moves slower than
//   contact_speed (leg lengths per second) until it rises or speeds past 1.5 times those
//   (hysteresis); gaps and contacts shorter than contact_min_seconds are filled and dropped.
//   The root's horizontal drift is cancelled while a foot is in contact (the mean of both when
//   both touch), then (leg_ik) two-bone IK holds each foot at its position at the contact's start
//   (horizontally; its height stays its own), keeping the foot's world orientation, with the lock
//   eased in and out over lock_blend_seconds.
// - Calm in pauses (before foot locking): inside each of the plan's pauses every joint's local
//   rotation and translation follow the motion through a first-order low pass of time constant
//   pause_calm_seconds, eased in over pause_ramp_seconds after the pause starts: a slower,
//   lagging copy, so the gestures settle while the speaker is silent, as a speaker's do. Where the pause ends the motion resumes by the same inertialization as a join,
//   over pause_ramp_seconds (docs/motion-db.md).
#pragma once

#include "orate/body/motion_database.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::body {

struct SynthesisOptions {
  // Output frame rate; 0 means the database's. Otherwise (0, 1000]. Default 0.
  double frame_rate = 0.0;
  // Blend window at each join, seconds; [0, 2] (0: root alignment only, no pose blend).
  // Default 0.4 (0.3 let the feet slide 0.36 cm/s against 0.20 on ZEGGS + Bandai:
  // benchmarks.md).
  double blend_seconds = 0.4;
  // Foot locking on or off. Default on.
  bool foot_locking = true;
  // Contact: foot height above the output's lowest foot height, in leg lengths; [0, 1].
  // Default 0.05.
  double contact_height = 0.05;
  // Contact: foot speed (world, horizontal and vertical), leg lengths per second; [0, 10].
  // Default 0.6 (0.3 let the feet slide 2-3 cm/s at joins on ZEGGS + Bandai: benchmarks.md).
  double contact_speed = 0.6;
  // Contact: shortest contact kept and shortest gap between two contacts kept, seconds; [0, 2].
  // Default 0.1.
  double contact_min_seconds = 0.1;
  // Leg IK holding the contact feet in place (with foot_locking; off: the root correction only).
  // Default on.
  bool leg_ik = true;
  // Ease-in of a foot lock from the contact's start and ease-out after its end, seconds; [0, 1]
  // (0: one frame). Default 0.15.
  double lock_blend_seconds = 0.15;
  // Calm in pauses: time constant of the low pass the motion follows inside a pause, seconds;
  // [0, 5] (0: off). Default 0.3 (1 s held the motion so still that its resumes reached 1.9x
  // the in-clip jerk on ZEGGS + Bandai: benchmarks.md).
  double pause_calm_seconds = 0.3;
  // Calm: ease-in after a pause starts, and the blend back into the motion after it ends,
  // seconds; [0, 2]. Default 0.3.
  double pause_ramp_seconds = 0.3;
};

// Where a continued clip goes on from (streaming phrase by phrase): the previous clip's last two
// output frames, on db.skeleton, at the output frame rate of the clip being synthesized.
struct SynthesisContinuation {
  motion::Pose last;         // the previous clip's last frame
  motion::Pose before_last;  // the frame before it (or `last` again: no velocity)
};

// The plan as a clip on db.skeleton at options.frame_rate (or db.frame_rate) with
// round(plan.duration_seconds * frame_rate) frames (at least 1). Throws orate::Error on an empty
// plan, a database without frames, a planned node outside the database, a non-positive or
// non-finite warp or slot, a plan duration that is not positive, or an option out of range.
// Root alignment and foot locking use the database's bone map (hips, upper and lower legs, feet:
// every built database maps them); an unmapped one is an orate::Error.
//
// `from` (optional): the clip continues the one that ended with from->last; its first node is
// treated as a join after that clip (root alignment onto from->last's heading frame, then the
// inertialization from from->before_last -> from->last continued by one frame, over
// blend_seconds), so poses, the root and their velocities run on across the two clips. Pair it
// with RetrievalOptions::start_node = the previous plan's last node. Its poses must fit
// db.skeleton with finite values (else orate::Error). nullptr: a clip of its own (as before).
motion::Clip synthesize_motion(const MotionDatabase& db, const RetrievalPlan& plan,
                               const SynthesisOptions& options = {},
                               const SynthesisContinuation* from = nullptr);

}  // namespace orate::body
