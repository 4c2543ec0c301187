// Clip editing: interpolation, resampling, slicing, unit and axis conversion.
//
//   using namespace orate::motion;
//   Clip clip = read_bvh("take_120fps.bvh");
//   Clip at_30 = resample(clip, 30.0);                      // same duration, 30 frames a second
//   Clip middle = slice(at_30, 300, 600);                   // frames [300, 600)
//   Clip metres = change_length_unit(middle, 0.01);         // centimetres -> metres
//   Clip y_up = change_basis(metres, z_up_to_y_up());       // a Z-up capture made Y-up
//
// Every function returns a new clip and leaves its input unchanged; all throw orate::Error on an
// argument outside its documented range.
#pragma once

#include "orate/motion/skeleton.hpp"

namespace orate::motion {

// Per joint: rotations slerped along the shorter arc, translations linear; t in [0, 1]. Throws
// orate::Error when the poses differ in size.
Pose interpolate(const Pose& a, const Pose& b, double t);

// The pose at `seconds` (interpolated between frames; clamped to the first and last frame).
Pose sample(const Clip& clip, double seconds);

// The clip at another frame rate (> 0, at most 1000), keeping its duration: frame_count becomes
// round(frame_count * frame_rate / clip.frame_rate), at least 1.
Clip resample(const Clip& clip, double frame_rate);

// Frames [first_frame, end_frame) as a new clip; 0 <= first_frame < end_frame <= frame_count.
Clip slice(const Clip& clip, int first_frame, int end_frame);

// Multiplies every offset, End Site and translation by `scale` (> 0): 0.01 turns a centimetre
// clip into metres.
Clip change_length_unit(const Clip& clip, double scale);

// Rotates the whole clip, skeleton included, by `rotation` (orthonormal, determinant +1): world
// positions become rotation * position and every rest offset turns with them, so the rest pose
// turns too. Use z_up_to_y_up() to bring a Z-up capture into the Y-up convention.
Clip change_basis(const Clip& clip, const Mat3& rotation);

// -90 degrees about X: Z-up becomes Y-up, and a character facing -Y (Blender, 3ds Max) faces +Z.
Mat3 z_up_to_y_up();

}  // namespace orate::motion
