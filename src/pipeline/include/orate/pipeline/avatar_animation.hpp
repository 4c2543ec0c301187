// A performance on an avatar: the face track through the avatar's face mapping onto its morph
// targets, and the body motion retargeted onto its humanoid skeleton, as one AvatarAnimation for
// avatar::write_animated_glb (docs/avatar.md, "Animated GLB export").
//
//   orate::avatar::Avatar avatar = orate::avatar::load_avatar("brunette-t.glb");
//   orate::pipeline::Performance performance = orate::pipeline::animate(request);
//   auto animation = orate::pipeline::avatar_animation(performance, avatar);
//   orate::avatar::write_animated_glb(avatar, animation, "speech.glb");
#pragma once

#include "orate/avatar/animation_export.hpp"
#include "orate/pipeline/animate.hpp"

namespace orate::pipeline {

// One keyframe per face frame. Every mesh node with morph targets gets a weight track (targets
// nothing drives keep their default weight); the avatar's eye bones (Humanoid::left_eye,
// right_eye) get rotation tracks turning them, within the head, by the face's eyeLook* gaze, and
// gaze morph targets that would turn the eyeballs a second time keep their default weight; with
// body motion, every humanoid bone of the avatar gets a rotation track and the hips a translation
// track (the body retargeted by rest-pose alignment, motion::retarget, onto the avatar's rest
// pose). Throws orate::Error when the avatar has nothing to animate (no morph targets, no eye
// bones and no body, or a body and no humanoid skeleton).
avatar::AvatarAnimation avatar_animation(const Performance& performance,
                                         const avatar::Avatar& avatar);

// Body motion alone on the avatar (no face): one keyframe per frame of `body`, at its frame
// rate, retargeted as avatar_animation does. Throws orate::Error for an avatar without a
// humanoid skeleton.
avatar::AvatarAnimation body_animation(const motion::Clip& body, const motion::BoneMap& bones,
                                       const avatar::Avatar& avatar);

}  // namespace orate::pipeline
