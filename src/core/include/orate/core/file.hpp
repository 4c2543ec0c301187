// File helpers that keep the "no partial output" rule.
//
//   orate::AtomicOutput out(path);            // writes go to a temporary file beside `path`
//   write_something(out.temp_path());
//   out.commit();                              // rename onto `path`; without it the temp is
//   removed
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace orate {

class AtomicOutput {
 public:
  explicit AtomicOutput(std::filesystem::path target);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// Writes `contents` to `path` atomically; throws orate::Error naming the path on failure.
void write_text_file(const std::filesystem::path& path, std::string_view contents);

// Reads a whole file; throws orate::Error naming the path (missing, a directory, unreadable, or
// larger than max_bytes).
std::string read_text_file(const std::filesystem::path& path, std::size_t max_bytes);

}  // namespace orate
