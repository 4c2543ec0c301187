// Live Link Face CSV: the recording format of Epic's Live Link Face iPhone app, and orate's `.csv`
// face output.
//
//   auto track = orate::face::read_livelink_csv("take.csv");   // throws orate::Error on bad input
//   orate::face::write_livelink_csv("out.csv", track);          // atomic: no partial file
//
// Layout: a header `Timecode,BlendShapeCount,EyeBlinkLeft,...,TongueOut` followed by the nine
// rotations `HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,
// RightEyePitch,RightEyeRoll`, then one row per captured frame. The timecode is `HH:MM:SS:FF.mmm`:
// a time of day, FF the frame of the timecode clock (60 per second by default) and mmm the
// thousandths of that frame. BlendShapeCount is the number of value columns after it (61 with the
// rotations). docs/face.md describes the format and the reader's rules.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "orate/face/face_track.hpp"

namespace orate::face {

struct LiveLinkOptions {
  // Frames per second of the timecode clock (the FF field). Live Link Face counts 60. Reading
  // with 0 infers it: the smallest of 24, 25, 30, 48, 50, 60, 120 above the largest FF seen.
  // [0, 1000], whole numbers; writing needs a positive value.
  int timecode_fps = 60;
  // Reading: the track's frame rate. 0 (default) measures it from the rows (the median interval,
  // snapped to a whole rate within 0.5%). (0, 1000] otherwise. Ignored when writing.
  double fps = 0.0;
  // Reading: the longest gap between two rows that is bridged by interpolation (seconds); a longer
  // jump is an error. (0, 3600], default 1.
  double max_gap_seconds = 1.0;
  // Writing: write the nine rotation columns (zeros when the track has none), as the app does.
  bool write_rotations = true;
};

// Reads a file. Rows are placed on a uniform grid at the track's rate starting at the first row's
// timecode: each grid frame takes the nearest row within half a frame, and frames in a gap
// (dropped frames) are interpolated linearly between the rows around them. Weights are clamped
// to [0, 1] (ARKit reports values a little outside it); rotations are kept as written. Column
// names match ignoring case, in any order. Errors name the file and the line: empty file, no
// rows, a missing, unknown, duplicated or extra column, a row with too many or too few fields,
// a bad timecode or one not after the previous row, a non-numeric or non-finite value.
FaceTrack read_livelink_csv(const std::filesystem::path& file, const LiveLinkOptions& options = {});

// The same from text in memory; `source` names it in error messages.
FaceTrack parse_livelink_csv(std::string_view text, std::string_view source,
                             const LiveLinkOptions& options = {});

// Writes the track (checked with check_face_track first), atomically; frame i's timecode is
// start_time + i / fps. Throws orate::Error naming the file when it cannot be written, or for a
// track whose times are negative.
void write_livelink_csv(const std::filesystem::path& file, const FaceTrack& track,
                        const LiveLinkOptions& options = {});
std::string format_livelink_csv(const FaceTrack& track, const LiveLinkOptions& options = {});

// `HH:MM:SS:FF.mmm` for a time of day in seconds (wrapped to 24 hours), and back. parse_timecode
// throws orate::Error for malformed text or a field out of range (FF at or above timecode_fps).
std::string format_timecode(Seconds time, int timecode_fps);
Seconds parse_timecode(std::string_view text, int timecode_fps);

}  // namespace orate::face
