// The live protocol's messages; see protocol.hpp.
#include "orate/server/protocol.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "orate/face/arkit.hpp"

namespace orate::server {
namespace {

using nlohmann::json;

// Invalid UTF-8 (in an error's text) is replaced, never thrown on.
std::string dump(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

[[noreturn]] void bad(const std::string& message) { throw ProtocolError("bad_message", message); }

void append_float(std::string& out, float value) {
  if (!std::isfinite(value)) value = 0.0f;
  // 4 decimals is finer than any avatar shows (1e-4 of a weight, 0.006 degrees).
  const float scaled = std::round(value * 1e4f);
  const float rounded = std::isfinite(scaled) ? scaled / 1e4f : value;
  fmt::format_to(std::back_inserter(out), "{}", rounded == 0.0f ? 0.0f : rounded);
}

template <typename Range>
void append_array(std::string& out, const Range& values) {
  out += '[';
  bool first = true;
  for (float v : values) {
    if (!first) out += ',';
    first = false;
    append_float(out, v);
  }
  out += ']';
}

template <typename T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // little-endian hosts only (x86-64, arm64)
  out.append(bytes, sizeof(T));
}

void header(std::string& out, std::uint16_t kind) {
  out += "OFRM";
  put<std::uint16_t>(out, kProtocolVersion);
  put<std::uint16_t>(out, kind);
}

const json* field(const json& message, const char* name) {
  const auto it = message.find(name);
  return it == message.end() || it->is_null() ? nullptr : &*it;
}

ClientSkeleton parse_skeleton(const json& value) {
  if (!value.is_object()) bad("open: 'skeleton' must be an object with 'joints'");
  const json* joints = field(value, "joints");
  if (!joints || !joints->is_array() || joints->empty())
    bad("open: 'skeleton.joints' must be a non-empty array");
  if (joints->size() > 1024) bad("open: 'skeleton.joints' has more than 1024 joints");
  ClientSkeleton out;
  for (std::size_t i = 0; i < joints->size(); ++i) {
    const json& j = (*joints)[i];
    const std::string where = fmt::format("open: skeleton joint {}", i);
    if (!j.is_object()) bad(where + " must be an object");
    motion::Joint joint;
    joint.name = string_field(j, "name", "");
    if (joint.name.empty()) bad(where + " needs a 'name'");
    const double parent = number_field(j, "parent", -1.0);
    if (parent != std::floor(parent) || parent < -1.0 || parent >= static_cast<double>(i))
      bad(where + " ('" + joint.name + "'): 'parent' must be -1 or an earlier joint's index");
    joint.parent = static_cast<int>(parent);
    auto vector = [&](const char* name, std::size_t size, std::vector<double> fallback) {
      const json* v = field(j, name);
      if (!v) return fallback;
      if (!v->is_array() || v->size() != size)
        bad(where + ": '" + name + "' must be an array of " + std::to_string(size) + " numbers");
      std::vector<double> values;
      for (const json& x : *v) {
        if (!x.is_number() || !std::isfinite(x.get<double>()))
          bad(where + ": '" + name + "' must hold finite numbers");
        values.push_back(x.get<double>());
      }
      return values;
    };
    const std::vector<double> t = vector("translation", 3, {0.0, 0.0, 0.0});
    const std::vector<double> r = vector("rotation", 4, {0.0, 0.0, 0.0, 1.0});
    joint.offset = motion::Vec3(t[0], t[1], t[2]);
    motion::Quat q(r[3], r[0], r[1], r[2]);
    if (q.norm() < 1e-6) bad(where + ": 'rotation' is not a rotation (zero quaternion)");
    q.normalize();
    try {
      out.skeleton.add_joint(std::move(joint));
    } catch (const std::exception& e) {
      bad(where + ": " + e.what());
    }
    out.rest.rotations.push_back(q);
    out.rest.translations.push_back(motion::Vec3(t[0], t[1], t[2]));
  }
  return out;
}

}  // namespace

Message parse_message(std::string_view text) {
  Message message;
  try {
    message.json = json::parse(text);
  } catch (const json::exception&) {
    throw ProtocolError("bad_json", "the message is not valid JSON");
  }
  if (!message.json.is_object()) throw ProtocolError("bad_json", "the message is not a JSON object");
  const json* type = field(message.json, "type");
  if (!type || !type->is_string()) bad("the message has no string 'type'");
  message.type = type->get<std::string>();
  return message;
}

std::string string_field(const json& message, const char* name, std::string fallback) {
  const json* v = field(message, name);
  if (!v) return fallback;
  if (!v->is_string()) bad(fmt::format("'{}' must be a string", name));
  return v->get<std::string>();
}

double number_field(const json& message, const char* name, double fallback) {
  const json* v = field(message, name);
  if (!v) return fallback;
  if (!v->is_number() || !std::isfinite(v->get<double>()))
    bad(fmt::format("'{}' must be a number", name));
  return v->get<double>();
}

OpenRequest parse_open(const json& open) {
  OpenRequest out;
  const double version = number_field(open, "protocol", -1.0);
  if (version != kProtocolVersion)
    bad(fmt::format("open: 'protocol' must be {} (this server's version)", kProtocolVersion));
  LiveOptions& live = out.live;
  live.fps = number_field(open, "fps", 30.0);
  if (!(live.fps > 0.0 && live.fps <= 120.0)) bad("open: 'fps' must be in (0, 120]");
  live.lookahead = number_field(open, "lookahead", 0.5);
  if (!(live.lookahead >= 0.1 && live.lookahead <= 2.0))
    bad("open: 'lookahead' must be in [0.1, 2] seconds");
  live.language = string_field(open, "language", "");
  live.tts.voice = string_field(open, "voice", "");
  const std::string engine = string_field(open, "engine", "espeak");
  if (engine == "espeak") live.tts.engine = speech::TtsEngine::espeak;
  else if (engine == "flite") live.tts.engine = speech::TtsEngine::flite;
  else bad("open: 'engine' must be espeak or flite");
  // Checked now, not at every utterance.
  auto known = [](const std::vector<std::string>& names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  if (!live.language.empty() && !known(speech::tts_languages(), live.language))
    bad(fmt::format("open: unknown language '{}' (orate tts --list-languages)", live.language));
  static const std::vector<std::string> kFliteVoices = {"kal", "slt"};
  if (!live.tts.voice.empty() &&
      !known(engine == "flite" ? kFliteVoices : speech::espeak_voice_variants(), live.tts.voice))
    bad(fmt::format("open: unknown {} voice '{}' (orate tts --list-voices)", engine, live.tts.voice));
  const double rate = number_field(open, "rate", 175.0);
  if (!(rate >= 80.0 && rate <= 450.0)) bad("open: 'rate' must be in [80, 450] words per minute");
  live.tts.rate_wpm = static_cast<int>(std::lround(rate));
  const double seed = number_field(open, "seed", 0.0);
  if (seed < 0.0 || seed != std::floor(seed) || seed > 9.0e15)
    bad("open: 'seed' must be a non-negative integer");
  live.seed = static_cast<std::uint64_t>(seed);
  const std::string frames = string_field(open, "frames", "json");
  if (frames != "json" && frames != "binary") bad("open: 'frames' must be json or binary");
  out.binary_frames = frames == "binary";
  if (const json* audio = field(open, "audio")) {
    if (!audio->is_boolean()) bad("open: 'audio' must be true or false");
    out.audio = audio->get<bool>();
  }
  if (const json* targets = field(open, "morph_targets")) {
    if (!targets->is_array() || targets->size() > 4096)
      bad("open: 'morph_targets' must be an array of at most 4096 names");
    for (const json& name : *targets) {
      if (!name.is_string() || name.get<std::string>().empty())
        bad("open: 'morph_targets' must hold non-empty strings");
      live.morph_targets.push_back(name.get<std::string>());
    }
  }
  if (const json* skeleton = field(open, "skeleton"))
    live.skeleton = std::make_shared<ClientSkeleton>(parse_skeleton(*skeleton));
  return out;
}

std::string ready_json(const LiveSession& session, const std::string& id) {
  json out;
  out["type"] = "ready";
  out["protocol"] = kProtocolVersion;
  out["session"] = id;
  out["fps"] = session.options().fps;
  out["sample_rate"] = audio::kInternalSampleRate;
  json& shapes = out["blendshapes"] = json::array();
  for (int k = 0; k < face::kBlendShapeCount; ++k)
    shapes.push_back(std::string(face::name(static_cast<face::BlendShape>(k))));
  json& head = out["head"] = json::array();
  for (face::Rotation r : face::all_rotations()) head.push_back(face::livelink_name(r));
  out["joints"] = session.joint_names();
  out["parents"] = session.joint_parents();
  if (!session.options().morph_targets.empty()) {
    out["targets"] = session.driven_targets();
    out["unmapped_targets"] = session.unmapped_targets();
  }
  json& offsets = out["offsets"] = json::array();
  const auto rounded = [](float v) { return std::round(static_cast<double>(v) * 1e4) / 1e4; };
  for (const auto& o : session.joint_offsets())
    offsets.push_back({rounded(o[0]), rounded(o[1]), rounded(o[2])});
  out["limits"] = {{"message_bytes", kMaxMessageBytes},
                   {"say_bytes", kMaxSayBytes},
                   {"queued_utterances", kMaxQueuedUtterances},
                   {"client_audio_seconds", kMaxClientAudioSeconds},
                   {"unsent_bytes", kMaxUnsentBytes},
                   {"open_timeout_seconds", kOpenTimeoutSeconds}};
  return dump(out);
}

std::string frame_json(const LiveFrame& frame, double fps) {
  std::string out;
  out.reserve(2048 + frame.joints.size() * 32);
  fmt::format_to(std::back_inserter(out), R"({{"type":"frame","i":{},"t":{},"face":)", frame.index,
                 static_cast<double>(frame.index) / fps);
  append_array(out, frame.face);
  out += R"(,"head":)";
  append_array(out, frame.head);
  out += R"(,"root":)";
  append_array(out, frame.root);
  out += R"(,"joints":[)";
  for (std::size_t j = 0; j < frame.joints.size(); ++j) {
    if (j) out += ',';
    append_array(out, frame.joints[j]);
  }
  out += ']';
  if (!frame.targets.empty()) {
    out += R"(,"targets":)";
    append_array(out, frame.targets);
  }
  out += R"(,"utterance":)";
  out += frame.utterance.empty() ? "null" : dump(json(frame.utterance));
  out += '}';
  return out;
}

std::string frame_binary(const LiveFrame& frame, double fps) {
  std::string out;
  out.reserve(48 + (frame.face.size() + frame.head.size() + 3 + 4 * frame.joints.size() +
                    frame.targets.size()) * 4);
  header(out, 1);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(frame.index));
  put<double>(out, static_cast<double>(frame.index) / fps);
  put<std::uint16_t>(out, static_cast<std::uint16_t>(frame.face.size()));
  put<std::uint16_t>(out, static_cast<std::uint16_t>(frame.head.size()));
  put<std::uint16_t>(out, static_cast<std::uint16_t>(frame.joints.size()));
  put<std::uint16_t>(out, frame.utterance.empty() ? 0 : 1);
  put<std::uint16_t>(out, static_cast<std::uint16_t>(frame.targets.size()));
  for (float v : frame.face) put(out, v);
  for (float v : frame.head) put(out, v);
  for (float v : frame.root) put(out, v);
  for (const auto& q : frame.joints)
    for (float v : q) put(out, v);
  for (float v : frame.targets) put(out, v);
  return out;
}

std::string audio_json(const LiveAudio& audio) {
  json out;
  out["type"] = "audio";
  out["utterance"] = audio.utterance;
  out["t"] = audio.time;
  out["sample_rate"] = audio.sample_rate;
  out["pcm"] = base64(reinterpret_cast<const std::uint8_t*>(audio.pcm.data()),
                      audio.pcm.size() * sizeof(std::int16_t));
  return dump(out);
}

std::string audio_binary(const LiveAudio& audio) {
  std::string out;
  header(out, 2);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(audio.sample_rate));
  put<double>(out, audio.time);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(audio.pcm.size()));
  for (std::int16_t s : audio.pcm) put(out, s);
  return out;
}

std::string event_json(const LiveEvent& event) {
  json out;
  out["type"] = "utterance";
  out["id"] = event.id;
  out["event"] = event.event;
  out["t"] = event.time;
  if (event.event == "finished") out["duration"] = event.duration;
  if (event.event == "failed") out["message"] = event.message;
  return dump(out);
}

std::string error_json(std::string_view code, std::string_view message) {
  return dump(json{{"type", "error"}, {"code", code}, {"message", message}});
}

std::string base64(const std::uint8_t* data, std::size_t size) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const std::uint32_t n = (std::uint32_t{data[i]} << 16) |
                            (i + 1 < size ? std::uint32_t{data[i + 1]} << 8 : 0u) |
                            (i + 2 < size ? std::uint32_t{data[i + 2]} : 0u);
    out += kDigits[(n >> 18) & 63];
    out += kDigits[(n >> 12) & 63];
    out += i + 1 < size ? kDigits[(n >> 6) & 63] : '=';
    out += i + 2 < size ? kDigits[n & 63] : '=';
  }
  return out;
}

}  // namespace orate::server
