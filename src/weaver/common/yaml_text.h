#pragma once
/// Rendering YAML values for error messages, shared by every strict YAML reader.

#include <string>

namespace YAML {
class Node;
}  // namespace YAML

namespace weaver {

/// A node as it would read in the file: scalars quoted ('abc'), collections in flow style,
/// "null" for a missing or null node.
std::string ShowYamlNode(const YAML::Node& node);

}  // namespace weaver
