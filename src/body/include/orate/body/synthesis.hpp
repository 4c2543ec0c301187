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
// - Start and end at rest (start_at_rest, end_at_rest): the idle pose (idle_pose), turned and
//   placed onto the first frame's heading frame, held, then inertialized into the motion; at the
//   end a smootherstep blend of every joint into the idle pose on the heading frame where the
//   return starts, then held.
// - Arm turning limits (last): the shoulders, upper arms, forearms and hands follow their
//   orientations relative to the hips through a limiter of angular speed and of its change per
//   frame (max_arm_turn_degrees, max_arm_turn_change_degrees), so no joint snaps however fast
//   the source, the warp or a join asks it to turn; a continuation starts from its previous
//   clip's last two frames.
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
  // Arm turning limits (last): each arm joint's orientation relative to the hips (shoulder, upper
  // arm, forearm, hand) follows the motion's but turns at most max_arm_turn_degrees in one frame,
  // and its angular velocity changes by at most max_arm_turn_change_degrees from one frame to the
  // next, both per frame at 30 fps whatever the output rate; [0, 180] each, 0: no limit. Where
  // the motion asks for more (a wrist flipping over in a brisk gesture, a fast warp, a cut), the
  // joint catches up within a few frames instead of snapping. Defaults 24 and 18: under issue
  // 18's bars (30 and 25), with room for the retargeted avatar's own rest-pose differences.
  double max_arm_turn_degrees = 24.0;
  double max_arm_turn_change_degrees = 18.0;
  // Start and end at rest (issue 18, item 4): the clip begins in the database's idle pose
  // (idle_pose) held for rest_hold_seconds, then goes into the plan's motion by inertialization
  // over rest_blend_seconds (so the first gesture prepares from rest); and ends by easing into
  // the idle pose over rest_blend_seconds, held for the last rest_hold_seconds. Not at the start
  // of a continuation (it goes on from its previous clip). Defaults on; the live server, whose
  // pieces run on into each other, turns end_at_rest off.
  bool start_at_rest = true;
  bool end_at_rest = true;
  // [0, 2] s each. Defaults 0.1 and 0.3: short, so a first word's gesture still shows, and
  // within the 0.5 s the command line leaves after the last word (AnalyzeRequest::tail_seconds).
  double rest_hold_seconds = 0.1;
  double rest_blend_seconds = 0.3;
  // The arms follow the loudness (issue 18, item 5; the paper's rhythm term gives the timing,
  // this the size): each arm joint's turn away from the idle pose is scaled by 1 + loudness_gain
  // x (envelope / its mean while speaking - 1), bounded to 1 +- 0.5 (in a semantic gesture's
  // slot at least 1: never smaller than authored) and smoothed over about half a second
  // (plan.loudness; none when it is empty), before the joins blend and the turning limits.
  // [0, 2], 0: off. Default 1 (the built-in library on the ZEGGS speech, 6 seeds: envelope r
  // 0.42 -> 0.53; docs/benchmarks.md).
  double loudness_gain = 1.0;
};

// The database's idle pose: among its stillest frames (motion strength at most its 10th
// percentile), the one whose wrists hang lowest relative to the hips: hands at rest, whatever
// the rig (the built-in library's rest pose; arms hanging in mocap; never a T-pose).
motion::Pose idle_pose(const MotionDatabase& db);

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
