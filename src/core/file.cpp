#include "orate/core/file.hpp"

#include <fstream>
#include <random>
#include <system_error>

#include "orate/core/error.hpp"

namespace orate {

namespace fs = std::filesystem;

namespace {
fs::path make_temp_name(const fs::path& target) {
  std::random_device device;
  auto name = target.filename().string();
  return target.parent_path() / fmt::format(".{}.{:08x}.tmp", name, device());
}
}  // namespace

AtomicOutput::AtomicOutput(fs::path target) : target_(std::move(target)) {
  if (target_.empty()) fail("output path is empty");
  std::error_code ec;
  if (fs::is_directory(target_, ec)) fail("{}: output path is a directory", target_.string());
  auto parent = target_.parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    fail("{}: output folder {} does not exist", target_.string(), parent.string());
  temp_ = make_temp_name(target_);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicOutput::commit() {
  std::error_code ec;
  if (!fs::exists(temp_, ec)) fail("{}: nothing was written", target_.string());
  fs::rename(temp_, target_, ec);
  if (ec) fail("{}: cannot write output: {}", target_.string(), ec.message());
  committed_ = true;
}

void write_text_file(const fs::path& path, std::string_view contents) {
  AtomicOutput out(path);
  {
    std::ofstream stream(out.temp_path(), std::ios::binary);
    if (!stream) fail("{}: cannot open for writing", path.string());
    stream.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    stream.flush();
    if (!stream) fail("{}: write failed (disk full?)", path.string());
  }
  out.commit();
}

std::string read_text_file(const fs::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) fail("{}: file not found", path.string());
  if (fs::is_directory(path, ec)) fail("{}: is a directory, expected a file", path.string());
  auto size = fs::file_size(path, ec);
  if (ec) fail("{}: cannot read: {}", path.string(), ec.message());
  if (size > max_bytes)
    fail("{}: file is {} bytes, more than the limit of {} bytes", path.string(), size, max_bytes);
  std::ifstream stream(path, std::ios::binary);
  if (!stream) fail("{}: cannot open for reading", path.string());
  std::string contents(size, '\0');
  stream.read(contents.data(), static_cast<std::streamsize>(size));
  if (!stream) fail("{}: read failed", path.string());
  return contents;
}

}  // namespace orate
