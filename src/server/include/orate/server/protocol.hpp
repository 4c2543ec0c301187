// The live protocol's messages (docs/protocol.md): parsing what clients send and encoding what
// the server sends. No networking here.
//
//   auto message = orate::server::parse_message(text);       // throws ProtocolError
//   if (message.type == "open") options = orate::server::parse_open(message.json, db);
//   std::string out = orate::server::frame_json(frame, 30.0);
#pragma once

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>
#include <string_view>

#include "orate/server/live_session.hpp"

namespace orate::server {

inline constexpr int kProtocolVersion = 1;
inline constexpr std::size_t kMaxMessageBytes = 1 << 20;         // 1 MiB
inline constexpr std::size_t kMaxUnsentBytes = 4u << 20;         // 4 MiB
inline constexpr double kOpenTimeoutSeconds = 10.0;

// A message the server answers with an `error` (code: docs/protocol.md).
class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

struct Message {
  std::string type;
  nlohmann::json json;
};

// A text message: a JSON object with a string "type". Throws ProtocolError bad_json /
// bad_message.
Message parse_message(std::string_view text);

// The `open` message's session options. Throws ProtocolError bad_message naming the field.
struct OpenRequest {
  LiveOptions live;
  bool binary_frames = false;
  bool audio = true;
};
OpenRequest parse_open(const nlohmann::json& open);

// A field of a message, checked: the value, or `fallback` when absent. Throws ProtocolError
// bad_message when present with another type.
std::string string_field(const nlohmann::json& message, const char* name, std::string fallback);
double number_field(const nlohmann::json& message, const char* name, double fallback);

// Server messages.
std::string ready_json(const LiveSession& session, const std::string& id);
std::string frame_json(const LiveFrame& frame, double fps);
std::string frame_binary(const LiveFrame& frame, double fps);
std::string audio_json(const LiveAudio& audio);
std::string audio_binary(const LiveAudio& audio);
std::string event_json(const LiveEvent& event);
std::string error_json(std::string_view code, std::string_view message);

std::string base64(const std::uint8_t* data, std::size_t size);

}  // namespace orate::server
