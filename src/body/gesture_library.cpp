// Reading the authored gesture library; see gesture_library.hpp and docs/gestures.md.
#include "orate/body/gesture_library.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"

namespace orate::body {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxLibraryBytes = std::size_t{16} << 20;

void only_fields(const json& object, std::initializer_list<const char*> allowed,
                 const std::string& where) {
  for (const auto& [key, value] : object.items())
    if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; })) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail("{}: unknown field '{}' (fields: {})", where, key, list);
    }
}

std::string string_field(const json& object, const char* field, const std::string& where) {
  const auto it = object.find(field);
  if (it == object.end() || !it->is_string()) fail("{}: missing string field '{}'", where, field);
  return it->get<std::string>();
}

double number_field(const json& object, const char* field, double fallback, double low,
                    double high, const std::string& where) {
  const auto it = object.find(field);
  if (it == object.end()) return fallback;
  if (!it->is_number()) fail("{}: field '{}' must be a number", where, field);
  const double value = it->get<double>();
  if (!(value >= low && value <= high))
    fail("{}: field '{}' is {}, expected [{}, {}]", where, field, value, low, high);
  return value;
}

template <typename T>
T token(std::optional<T> value, std::string_view text, const char* what, const char* choices,
        const std::string& where) {
  if (!value) fail("{}: unknown {} '{}' ({})", where, what, text, choices);
  return *value;
}

HandPose hand_from(const json& object, const std::string& where) {
  if (!object.is_object()) fail("{} must be an object", where);
  only_fields(object, {"wrist", "palm", "shape", "towards"}, where);
  HandPose hand;
  const std::string wrist = string_field(object, "wrist", where);
  std::istringstream words(wrist);
  std::string height, lateral, depth, extra;
  if (!(words >> height >> lateral >> depth) || (words >> extra))
    fail("{}: wrist '{}' must be three words: height lateral depth (e.g. \"chest near far\")",
         where, wrist);
  hand.wrist.height = token(height_named(height), height, "height",
                            "low, belly, chest, heart, shoulder, face, high", where);
  hand.wrist.lateral = token(lateral_named(lateral), lateral, "lateral place",
                             "across, centre, near, side, periphery", where);
  hand.wrist.depth = token(depth_named(depth), depth, "depth", "close, near, far", where);
  const std::string palm = string_field(object, "palm", where);
  hand.palm = token(palm_named(palm), palm, "palm", "down, up, forward, inward, body, outward", where);
  const std::string shape = string_field(object, "shape", where);
  hand.shape = token(hand_shape_named(shape), shape, "hand shape",
                     "relaxed, open, spread, fist, point, two, three, four, thumbs_up, chop", where);
  if (object.contains("towards")) {
    const std::string towards = string_field(object, "towards", where);
    std::istringstream directions(towards);
    std::string first, second, third;
    directions >> first >> second >> third;
    if (first.empty() || !third.empty())
      fail("{}: towards '{}' must be one direction or two (e.g. \"forward in\")", where, towards);
    const auto direction = [&](const std::string& name) {
      return token(towards_named(name), name, "direction", "natural, out, in, up, down, forward, back",
                   where);
    };
    hand.towards = direction(first);
    if (!second.empty()) {
      hand.towards_also = direction(second);
      const auto opposite = [](Towards a, Towards b) {
        const auto pair = [&](Towards x, Towards y) { return (a == x && b == y) || (a == y && b == x); };
        return pair(Towards::out, Towards::in) || pair(Towards::up, Towards::down) ||
               pair(Towards::forward, Towards::back);
      };
      if (hand.towards == Towards::natural || hand.towards_also == Towards::natural ||
          hand.towards == hand.towards_also || opposite(hand.towards, hand.towards_also))
        fail("{}: towards '{}' needs two different directions, neither natural nor opposite",
             where, towards);
    }
  }
  return hand;
}

GesturePhase phase_from(const json& object, const std::string& where) {
  if (!object.is_object()) fail("{} must be an object", where);
  only_fields(object, {"phase", "seconds", "left", "right", "overshoot", "head", "body"}, where);
  GesturePhase phase;
  const std::string kind = string_field(object, "phase", where);
  if (kind == "preparation") phase.kind = PhaseKind::preparation;
  else if (kind == "stroke") phase.kind = PhaseKind::stroke;
  else if (kind == "hold") phase.kind = PhaseKind::hold;
  else if (kind == "retraction") phase.kind = PhaseKind::retraction;
  else fail("{}: unknown phase '{}' (preparation, stroke, hold, retraction)", where, kind);
  if (object.find("seconds") == object.end()) fail("{}: missing number field 'seconds'", where);
  phase.seconds = number_field(object, "seconds", 0.0, 0.01, 5.0, where);
  if (const auto it = object.find("left"); it != object.end()) phase.left = hand_from(*it, where + ": left");
  if (const auto it = object.find("right"); it != object.end()) phase.right = hand_from(*it, where + ": right");
  phase.overshoot = number_field(object, "overshoot", 0.0, 0.0, 0.5, where);
  if (phase.overshoot > 0.0 && phase.kind != PhaseKind::stroke)
    fail("{}: only a stroke overshoots", where);
  if (const auto it = object.find("head"); it != object.end()) {
    const std::string head_where = where + ": head";
    if (!it->is_object()) fail("{} must be an object", head_where);
    only_fields(*it, {"move", "degrees"}, head_where);
    const std::string move = string_field(*it, "move", head_where);
    if (move == "nod") phase.head = HeadMove::nod;
    else if (move == "shake") phase.head = HeadMove::shake;
    else if (move == "tilt") phase.head = HeadMove::tilt;
    else fail("{}: unknown move '{}' (nod, shake, tilt)", head_where, move);
    phase.head_degrees = number_field(*it, "degrees", 10.0, 0.0, 45.0, head_where);
  }
  if (const auto it = object.find("body"); it != object.end()) {
    const std::string body_where = where + ": body";
    if (!it->is_object()) fail("{} must be an object", body_where);
    only_fields(*it, {"lean", "twist", "shrug"}, body_where);
    phase.body = BodyPose{number_field(*it, "lean", 0.0, -30.0, 30.0, body_where),
                          number_field(*it, "twist", 0.0, -45.0, 45.0, body_where),
                          number_field(*it, "shrug", 0.0, 0.0, 30.0, body_where)};
  }
  return phase;
}

}  // namespace

GestureLibrary parse_gesture_library(std::string_view json_text, std::string_view source) {
  json root;
  try {
    root = json::parse(json_text.begin(), json_text.end());
  } catch (const json::parse_error& error) {
    fail("{}: not valid JSON ({})", source, error.what());
  }
  const std::string where(source);
  if (!root.is_object()) fail("{}: a gesture library must be a JSON object", where);
  only_fields(root, {"format", "version", "rest", "gestures", "brisk"}, where);
  if (root.value("format", std::string()) != kGestureFormat)
    fail("{}: not an orate gesture library (\"format\": \"{}\" expected)", where, kGestureFormat);
  if (root.value("version", 0) != kGestureVersion)
    fail("{}: gesture library version {} is not supported (this orate reads version {})", where,
         root.value("version", 0), kGestureVersion);
  GestureLibrary library;
  library.source = std::string(source);
  library.rest_left = library.rest_right = {{Height::low, Lateral::side, Depth::close}, Palm::inward,
                                            HandShape::relaxed};
  if (const auto rest = root.find("rest"); rest != root.end()) {
    if (!rest->is_object()) fail("{}: field 'rest' must be an object", where);
    only_fields(*rest, {"left", "right"}, where + ": rest");
    if (rest->contains("left")) library.rest_left = hand_from((*rest)["left"], where + ": rest: left");
    if (rest->contains("right")) library.rest_right = hand_from((*rest)["right"], where + ": rest: right");
  }
  if (const auto brisk = root.find("brisk"); brisk != root.end()) {
    const std::string brisk_where = where + ": brisk";
    if (!brisk->is_object()) fail("{} must be an object", brisk_where);
    only_fields(*brisk, {"movement", "hold", "amplitude"}, brisk_where);
    const BriskForm defaults;
    library.brisk = BriskForm{number_field(*brisk, "movement", defaults.movement, 0.3, 1.0, brisk_where),
                              number_field(*brisk, "hold", defaults.hold, 0.1, 1.0, brisk_where),
                              number_field(*brisk, "amplitude", defaults.amplitude, 0.5, 1.0, brisk_where)};
  }
  const auto gestures = root.find("gestures");
  if (gestures == root.end() || !gestures->is_array() || gestures->empty())
    fail("{}: field 'gestures' must be a non-empty array", where);
  std::set<std::string> names;
  for (std::size_t g = 0; g < gestures->size(); ++g) {
    const json& item = (*gestures)[g];
    std::string here = fmt::format("{}: gesture {}", where, g);
    if (!item.is_object()) fail("{} must be an object", here);
    only_fields(item, {"name", "kind", "phases", "mirror"}, here);
    Gesture gesture;
    gesture.name = string_field(item, "name", here);
    here = fmt::format("{}: gesture '{}'", where, gesture.name);
    if (!names.insert(gesture.name).second) fail("{}: the name is used twice", here);
    if (const auto it = item.find("mirror"); it != item.end()) {
      if (!it->is_boolean()) fail("{}: field 'mirror' must be true or false", here);
      gesture.mirrorable = it->get<bool>();
    }
    const std::string kind = item.value("kind", std::string("beat"));
    if (kind != "beat") {
      gesture.kind = text::semantic_kind_named(kind);
      if (!gesture.kind || *gesture.kind == text::SemanticKind::clip)
        fail("{}: unknown kind '{}' (beat, or one of the 24 semantic kinds)", here, kind);
    }
    const auto phases = item.find("phases");
    if (phases == item.end() || !phases->is_array() || phases->empty())
      fail("{}: field 'phases' must be a non-empty array", here);
    for (std::size_t p = 0; p < phases->size(); ++p)
      gesture.phases.push_back(phase_from((*phases)[p], fmt::format("{}: phase {}", here, p)));
    if (std::none_of(gesture.phases.begin(), gesture.phases.end(),
                     [](const GesturePhase& p) { return p.kind == PhaseKind::stroke; }))
      fail("{}: has no stroke phase", here);
    library.gestures.push_back(std::move(gesture));
  }
  return library;
}

GestureLibrary load_gesture_library(const std::filesystem::path& path) {
  return parse_gesture_library(read_text_file(path, kMaxLibraryBytes), path.string());
}

}  // namespace orate::body
