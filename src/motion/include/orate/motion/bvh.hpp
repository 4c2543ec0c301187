// BVH (Biovision Hierarchy) motion files: reading and writing.
//
//   using namespace orate::motion;
//   Clip clip = read_bvh("take.bvh");                       // throws orate::Error on bad input
//   Clip in_metres = read_bvh("take.bvh", {.length_scale = 0.01});
//   write_bvh("copy.bvh", clip);                            // atomic: no partial file on failure
//
// What the reader accepts: any number of ROOTs; JOINTs with 0 to 6 channels in any order (each
// rotation order follows the order of its rotation channels; position channels replace the
// matching component of the OFFSET); End Sites; names with spaces or namespaces
// ("mixamorig:Hips"); LF or CRLF line ends, tabs or spaces, a UTF-8 byte-order mark; numbers in
// any C format ("1.8e-05", "+3"). One frame per line in the MOTION block. A rounded Frame Time
// ("0.0333333") gives the whole frame rate it stands for (30) when within 0.01%. The file's unit and up
// axis are kept as they are (see clip.hpp for converting, retarget.hpp for detecting them).
//
// What it refuses, with "FILE:LINE: problem": a missing or unreadable file, an empty file, a
// malformed HIERARCHY (missing brace, OFFSET or CHANNELS, an unknown channel name, a channel
// listed twice, a duplicate joint name), Frames: 0, a Frame Time that is not a positive number,
// a frame line with more or fewer values than the channels declare, a value that is not a finite
// number (NaN, inf), and a MOTION block with fewer frames than Frames: says. Extra frame lines
// beyond Frames: are ignored with a warning.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "orate/motion/skeleton.hpp"

namespace orate::motion {

struct BvhReadOptions {
  // Multiplies every offset, End Site and position value as they are read; > 0. Default 1 keeps
  // the file's unit; 0.01 reads a centimetre file in metres.
  double length_scale = 1.0;
  // Files larger than this are refused (a guard against reading the wrong file); > 0.
  std::size_t max_file_bytes = std::size_t{1} << 30;
};

// Reads a BVH file. Throws orate::Error naming the file and line on bad input.
Clip read_bvh(const std::filesystem::path& path, const BvhReadOptions& options = {});

// Parses BVH text; `source_name` names it in error messages.
Clip parse_bvh(std::string_view text, std::string_view source_name,
               const BvhReadOptions& options = {});

struct BvhWriteOptions {
  // Digits after the decimal point for offsets, positions and angles (degrees); [1, 12].
  int decimals = 6;
  // Choose, per frame, the Euler solution nearest the previous frame's angles so curves do not
  // jump by 360 degrees (what animators' tools expect). Off: every frame takes the principal
  // solution (second angle in [-90, 90]).
  bool continuous_angles = true;
};

// BVH text for a clip. Joints are written depth first from each root (so a skeleton built in
// another order reads back with other indices but the same names). Throws orate::Error when a
// frame needs a degree of freedom the skeleton's channels cannot store (a rotation on a joint
// without rotation channels, a moved joint without position channels) or the clip is empty.
std::string format_bvh(const Clip& clip, const BvhWriteOptions& options = {});

// Writes format_bvh(clip) to `path` atomically.
void write_bvh(const std::filesystem::path& path, const Clip& clip,
               const BvhWriteOptions& options = {});

}  // namespace orate::motion
