// ASCII string helpers shared by the parsers (file formats, CLI options, names in rigs and
// dictionaries). They leave non-ASCII bytes alone, so UTF-8 text passes through unchanged.
//
//   if (orate::iequals_ascii(name, "Hips")) ...
//   auto ext = orate::ascii_lower(path.extension().string());
#pragma once

#include <string>
#include <string_view>

namespace orate {

std::string ascii_lower(std::string_view text);
std::string ascii_upper(std::string_view text);
bool iequals_ascii(std::string_view a, std::string_view b);
std::string_view trim_ascii(std::string_view text);  // spaces, tabs, CR, LF, VT, FF at both ends

}  // namespace orate
