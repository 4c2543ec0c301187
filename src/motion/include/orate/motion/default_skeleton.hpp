// orate's own humanoid skeleton: the rig of the built-in avatar and the skeleton the built-in
// gesture library is realised on (docs/motion.md, "Default skeleton"). Ready Player Me / Mixamo
// joint names, so retargeting maps it by name; three joints per finger, eye joints; metres, +Y
// up, facing +Z, in a T-pose (arms along the X axis, palms down, thumbs forward).
//
//   orate::motion::Skeleton skeleton = orate::motion::default_skeleton();      // 1.72 m tall
//   orate::motion::Skeleton tall = orate::motion::default_skeleton(1.9);
//   orate::motion::BoneMap bones = orate::motion::map_bones(skeleton);         // every bone
#pragma once

#include "orate/motion/skeleton.hpp"

namespace orate::motion {

// Proportions of an adult (head about 1/7.5 of the height, arm span equal to the height), scaled
// to `height` metres from the floor (the soles) to the top of the head (Head's end site). Throws
// orate::Error for a height outside [1.0, 2.5].
Skeleton default_skeleton(double height = 1.72);

}  // namespace orate::motion
