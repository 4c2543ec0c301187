#include "orate/face/fusion.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "orate/core/error.hpp"
#include "orate/face/eyes.hpp"
#include "orate/speech/phonemes.hpp"

namespace orate::face {

namespace {

// Names the stage in option errors.
constexpr const char* kWhat = "fusion";

constexpr std::array<BlendShape, 16> kLipOwned = {
    BlendShape::jawForward,
    BlendShape::jawRight,
    BlendShape::jawLeft,
    BlendShape::jawOpen,
    BlendShape::mouthClose,
    BlendShape::mouthFunnel,
    BlendShape::mouthPucker,
    BlendShape::mouthRollLower,
    BlendShape::mouthRollUpper,
    BlendShape::mouthPressLeft,
    BlendShape::mouthPressRight,
    BlendShape::mouthLowerDownLeft,
    BlendShape::mouthLowerDownRight,
    BlendShape::mouthUpperUpLeft,
    BlendShape::mouthUpperUpRight,
    BlendShape::tongueOut,
};

bool is_gaze(BlendShape s) {
  switch (s) {
    case BlendShape::eyeLookDownLeft:
    case BlendShape::eyeLookInLeft:
    case BlendShape::eyeLookOutLeft:
    case BlendShape::eyeLookUpLeft:
    case BlendShape::eyeLookDownRight:
    case BlendShape::eyeLookInRight:
    case BlendShape::eyeLookOutRight:
    case BlendShape::eyeLookUpRight:
      return true;
    default:
      return false;
  }
}

bool is_blink(BlendShape s) {
  return s == BlendShape::eyeBlinkLeft || s == BlendShape::eyeBlinkRight;
}

void check_grid(const FaceTrack& lips, const FaceTrack& layer, const char* name) {
  if (layer.frame_count == 0) return;
  if (layer.frame_count != lips.frame_count || std::abs(layer.fps - lips.fps) > 1e-9 ||
      std::abs(layer.start_time - lips.start_time) > 1e-9)
    fail(
        "fuse_face: the {} layer ({} frames at {} fps from {} s) is not on the lips' grid ({} "
        "frames at {} fps from {} s)",
        name, layer.frame_count, layer.fps, layer.start_time, lips.frame_count, lips.fps,
        lips.start_time);
}

// Largest step `step` between frames, without lag: the mean of a forward and a backward
// rate-limited pass (each keeps the bound, so their mean does too).
void limit_rate(std::vector<float>& curve, float step) {
  if (curve.size() < 2) return;
  std::vector<float> forward = curve, backward = curve;
  for (std::size_t i = 1; i < curve.size(); ++i)
    forward[i] = std::clamp(forward[i], forward[i - 1] - step, forward[i - 1] + step);
  for (std::size_t i = curve.size() - 1; i-- > 0;)
    backward[i] = std::clamp(backward[i], backward[i + 1] - step, backward[i + 1] + step);
  for (std::size_t i = 0; i < curve.size(); ++i) curve[i] = 0.5f * (forward[i] + backward[i]);
}

}  // namespace

std::span<const BlendShape> lip_owned_channels() {
  return kLipOwned;
}

bool lip_owned(BlendShape shape) {
  auto owned = lip_owned_channels();
  return std::find(owned.begin(), owned.end(), shape) != owned.end();
}

std::vector<float> speaking_weight(const FaceTrack& grid, const speech::SpeechTrack& speech,
                                   double ramp_seconds) {
  std::vector<float> weight(static_cast<std::size_t>(grid.frame_count), 0.0f);
  std::vector<std::pair<Seconds, Seconds>> spans;
  for (const auto& p : speech.phonemes) {
    if (p.value.symbol == speech::kSilence) continue;
    if (!spans.empty() && p.start <= spans.back().second + 1e-9)
      spans.back().second = std::max(spans.back().second, p.end);
    else
      spans.emplace_back(p.start, p.end);
  }
  if (spans.empty()) return weight;
  // A frame next to speech counts as speech, so that sampling between two frames at a phoneme
  // boundary never mixes in a pause's expression.
  const double frame = 1.0 / grid.fps;
  std::size_t k = 0;
  for (int f = 0; f < grid.frame_count; ++f) {
    const Seconds t = grid.frame_time(f);
    while (k + 1 < spans.size() && spans[k].second < t) ++k;
    double distance = 1e300;
    for (std::size_t j = k > 0 ? k - 1 : 0; j <= std::min(k + 1, spans.size() - 1); ++j) {
      const auto [a, b] = spans[j];
      distance = std::min(distance, t < a ? a - t : t > b ? t - b : 0.0);
    }
    distance = std::max(0.0, distance - frame);
    weight[f] = ramp_seconds > 0.0
                    ? static_cast<float>(std::clamp(1.0 - distance / ramp_seconds, 0.0, 1.0))
                    : (distance <= 0.0 ? 1.0f : 0.0f);
  }
  return weight;
}

FaceTrack fuse_face(const FaceTrack& lips, const speech::SpeechTrack& speech,
                    const FaceLayers& layers, const FusionOptions& options) {
  check_option(kWhat, "speech_ramp_seconds", options.speech_ramp_seconds, 0, 1);
  check_option(kWhat, "upper_rate", options.upper_rate, 0.5, 100);
  check_option(kWhat, "gaze_rate", options.gaze_rate, 0.5, 100);
  check_option(kWhat, "blink_open_rate", options.blink_open_rate, 0.5, 100);
  check_face_track(lips);
  check_grid(lips, layers.upper, "upper face");
  check_grid(lips, layers.expressions, "expression");
  check_grid(lips, layers.eyes, "eye");
  const int n = lips.frame_count;
  if (!layers.head.empty() && layers.head.size() != static_cast<std::size_t>(n) * 3)
    fail("fuse_face: head rotations have {} values for {} frames (3 per frame)", layers.head.size(),
         n);

  FaceTrack out = FaceTrack::neutral(lips.fps, n, true, lips.start_time);
  out.weights = lips.weights;
  const auto speaking = speaking_weight(lips, speech, options.speech_ramp_seconds);
  auto value = [&](const FaceTrack& layer, int f, BlendShape s) {
    return layer.frame_count > 0 ? layer.at(f, s) : 0.0f;
  };
  std::vector<float> added(static_cast<std::size_t>(n));
  for (BlendShape shape : all_blend_shapes()) {
    const bool owned = lip_owned(shape);
    for (int f = 0; f < n; ++f) {
      added[f] = value(layers.expressions, f, shape) + value(layers.upper, f, shape) +
                 (is_blink(shape) ? 0.0f : value(layers.eyes, f, shape));
    }
    const double rate = is_gaze(shape) ? options.gaze_rate : options.upper_rate;
    limit_rate(added, static_cast<float>(rate / lips.fps));
    // After the rate limit, so that smoothing cannot carry an expression into speech.
    if (owned)
      for (int f = 0; f < n; ++f) added[f] *= 1.0f - speaking[f];
    if (is_blink(shape)) {
      const float open_step = static_cast<float>(options.blink_open_rate / lips.fps);
      float previous = 0.0f;
      for (int f = 0; f < n; ++f) {
        float other = std::clamp(added[f], 0.0f, 1.0f);
        float lid = 1.0f - (1.0f - other) * (1.0f - value(layers.eyes, f, shape));
        previous = f == 0 ? lid : std::max(lid, previous - open_step);
        added[f] = previous;
      }
    }
    for (int f = 0; f < n; ++f)
      out.set(f, shape, std::clamp(lips.at(f, shape) + added[f], 0.0f, 1.0f));
  }
  for (int f = 0; f < n; ++f) {
    // ARKit's lips meet at mouthClose == jawOpen; more would push them through each other.
    out.set(f, BlendShape::mouthClose,
            std::min(out.at(f, BlendShape::mouthClose), out.at(f, BlendShape::jawOpen)));
    float* rotation = out.rotations.data() + static_cast<std::size_t>(f) * kRotationCount;
    if (!layers.head.empty())
      for (int k = 0; k < 3; ++k) rotation[k] = layers.head[static_cast<std::size_t>(f) * 3 + k];
    auto w = [&](BlendShape s) { return static_cast<double>(out.at(f, s)); };
    rotation[index(Rotation::leftEyeYaw)] = static_cast<float>(
        kEyeYawRadians * (w(BlendShape::eyeLookInLeft) - w(BlendShape::eyeLookOutLeft)));
    rotation[index(Rotation::rightEyeYaw)] = static_cast<float>(
        kEyeYawRadians * (w(BlendShape::eyeLookOutRight) - w(BlendShape::eyeLookInRight)));
    rotation[index(Rotation::leftEyePitch)] = static_cast<float>(
        kEyePitchRadians * (w(BlendShape::eyeLookDownLeft) - w(BlendShape::eyeLookUpLeft)));
    rotation[index(Rotation::rightEyePitch)] = static_cast<float>(
        kEyePitchRadians * (w(BlendShape::eyeLookDownRight) - w(BlendShape::eyeLookUpRight)));
  }
  return out;
}

}  // namespace orate::face
