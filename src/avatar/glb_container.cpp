// The GLB container, read and written (glTF 2.0 spec, "Binary glTF Layout"); see
// gltf_internal.hpp.
#include <algorithm>
#include <cctype>
#include <cstring>

#include "gltf_internal.hpp"
#include "orate/core/error.hpp"

namespace orate::avatar {
namespace {

constexpr std::uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr std::uint32_t kGlbVersion = 2;
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr std::size_t kGlbHeaderBytes = 12;
constexpr std::size_t kChunkHeaderBytes = 8;

std::uint32_t read_u32(std::span<const std::uint8_t> bytes, std::size_t at) {
  std::uint32_t value = 0;
  std::memcpy(&value, bytes.data() + at, sizeof value);
  return value;
}

}  // namespace

GltfParts split_gltf(std::span<const std::uint8_t> bytes, const std::string& name) {
  GltfParts container;
  std::string_view text;
  if (bytes.size() >= 4 && read_u32(bytes, 0) == kGlbMagic) {
    container.binary = true;
    if (bytes.size() < kGlbHeaderBytes + kChunkHeaderBytes)
      fail("{}: truncated GLB: {} bytes, less than a header", name, bytes.size());
    auto version = read_u32(bytes, 4);
    auto length = read_u32(bytes, 8);
    if (version != kGlbVersion)
      fail("{}: GLB version {} is not supported (only glTF 2.0)", name, version);
    if (length > bytes.size())
      fail("{}: truncated GLB: header says {} bytes, the file has {}", name, length, bytes.size());
    bytes = bytes.first(length);
    std::size_t at = kGlbHeaderBytes;
    bool have_json = false;
    while (at + kChunkHeaderBytes <= bytes.size()) {
      std::size_t chunk_length = read_u32(bytes, at);
      auto chunk_type = read_u32(bytes, at + 4);
      at += kChunkHeaderBytes;
      if (chunk_length > bytes.size() - at)
        fail("{}: truncated GLB: chunk at byte {} claims {} bytes, {} remain", name,
             at - kChunkHeaderBytes, chunk_length, bytes.size() - at);
      auto chunk = bytes.subspan(at, chunk_length);
      if (!have_json) {
        if (chunk_type != kChunkJson) fail("{}: GLB's first chunk is not JSON", name);
        text = {reinterpret_cast<const char*>(chunk.data()), chunk.size()};
        have_json = true;
      } else if (chunk_type == kChunkBin && container.bin.empty()) {
        container.bin = chunk;
      }
      at += (chunk_length + 3) & ~std::size_t{3};
    }
    if (!have_json) fail("{}: truncated GLB: no JSON chunk", name);
  } else {
    auto first = std::find_if(bytes.begin(), bytes.end(),
                              [](std::uint8_t c) { return !std::isspace(c); });
    if (first == bytes.end() || *first != '{')
      fail("{}: not a glTF or GLB file (no 'glTF' magic and no JSON object)", name);
    text = {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
  container.json = text;
  return container;
}

std::vector<std::uint8_t> build_glb(const std::string& json_text,
                                      std::span<const std::uint8_t> bin) {
  auto padded = [](std::size_t n) { return (n + 3) & ~std::size_t{3}; };
  std::size_t json_length = padded(json_text.size());
  std::size_t total = kGlbHeaderBytes + kChunkHeaderBytes + json_length +
                      (bin.empty() ? 0 : kChunkHeaderBytes + padded(bin.size()));
  std::vector<std::uint8_t> out(total, 0);
  auto put = [&out](std::size_t at, std::uint32_t v) { std::memcpy(out.data() + at, &v, 4); };
  put(0, kGlbMagic);
  put(4, kGlbVersion);
  put(8, static_cast<std::uint32_t>(total));
  put(12, static_cast<std::uint32_t>(json_length));
  put(16, kChunkJson);
  std::memcpy(out.data() + 20, json_text.data(), json_text.size());
  std::fill(out.begin() + 20 + static_cast<std::ptrdiff_t>(json_text.size()),
            out.begin() + 20 + static_cast<std::ptrdiff_t>(json_length), ' ');
  if (!bin.empty()) {
    std::size_t at = 20 + json_length;
    put(at, static_cast<std::uint32_t>(padded(bin.size())));
    put(at + 4, kChunkBin);
    std::memcpy(out.data() + at + 8, bin.data(), bin.size());
  }
  return out;
}

}  // namespace orate::avatar
