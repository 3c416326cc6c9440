#pragma once
// What every YAML input of cpsm refuses before reading it (scenarios and ROS map files alike):
// a key twice in one mapping (YAML readers disagree on which one wins) and nesting deeper than
// kMaxYamlNesting (a few kilobytes of brackets would otherwise cost gigabytes).
#include <cpsm/scenario/scenario.hpp>

#include <fmt/format.h>
#include <set>
#include <string>
#include <yaml-cpp/yaml.h>

namespace cpsm::detail {

/// Deepest nesting of sequences and mappings accepted; a scenario needs 5 (robots, a robot, its
/// path, a point).
inline constexpr int kMaxYamlNesting = 32;

inline int yaml_line(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

/// Throws ScenarioError (the field and its line) for a repeated key or too deep a nesting.
inline void reject_duplicate_keys(const YAML::Node& node, const std::string& field, const std::string& source,
                                  int depth = 0) {
  if ((node.IsMap() || node.IsSequence()) && depth >= kMaxYamlNesting) {
    throw ScenarioError(source, field.empty() ? "(root)" : field, yaml_line(node),
                        fmt::format("nested deeper than {} lists and mappings", kMaxYamlNesting));
  }
  if (node.IsMap()) {
    std::set<std::string> keys;
    for (const auto& item : node) {
      const std::string key = item.first.IsScalar() ? item.first.Scalar() : "(a non-scalar key)";
      const std::string f = field.empty() ? key : field + "." + key;
      if (!keys.insert(key).second) throw ScenarioError(source, f, yaml_line(item.first), "the key appears twice in one mapping");
      reject_duplicate_keys(item.second, f, source, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      reject_duplicate_keys(node[i], fmt::format("{}[{}]", field, i), source, depth + 1);
    }
  }
}

/// A quoted scalar ("10") is a string, in YAML as in JSON: not a number.
inline bool quoted(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "?"; }

/// Before the node tree is built: refuses (ScenarioError with the field and line) more robots or
/// obstacle vertices than limits.hpp accepts, nesting deeper than kMaxYamlNesting and YAML
/// aliases, from the parser's events alone (memory independent of the file's size).
void precount(const std::string& text, const std::string& source);

}  // namespace cpsm::detail
