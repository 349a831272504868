#pragma once
/// Rendering YAML values for error messages, shared by every strict YAML reader.

#include <cstddef>
#include <string>

namespace YAML {
class Node;
}  // namespace YAML

namespace weaver {

/// Longest value an error message quotes, in characters; longer ones are cut.
inline constexpr std::size_t kMaxShownValue = 60;

/// A node as it would read in the file: scalars quoted ('abc'), collections in flow style,
/// "null" for a missing or null node. Control characters and bytes that are not UTF-8 show as
/// \xNN; a value longer than kMaxShownValue is cut and says how long it was.
std::string ShowYamlNode(const YAML::Node& node);

/// Why `text` cannot be a YAML file ("binary data (a NUL byte at byte 17)", "not UTF-8 text
/// (byte 0xC3 at byte 4)"), or "" for text that may be.
std::string NotTextReason(const std::string& text);

}  // namespace weaver
