// Counting a scenario's robots and obstacle vertices from the YAML parser's events, before any
// node tree is built: a 29 MB scenario of half a million rectangles is refused in a second and a
// few megabytes instead of after a minute and gigabytes.
#include <cpsm/geometry/limits.hpp>

#include "yaml_strict.hpp"

#include <sstream>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

namespace cpsm::detail {

namespace {

class Counter : public YAML::EventHandler {
 public:
  explicit Counter(std::string source) : source_(std::move(source)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { value(mark, ""); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    // An alias repeats a whole subtree: a few bytes of them would stand for gigabytes.
    throw ScenarioError(source_, "", mark.line + 1, "YAML aliases (*name) are not read: write the values out");
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string& text) override {
    value(mark, text);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool map = false;
    bool at_key = true;  // a map's next scalar is a key
    std::string key;     // the key whose value is being read (maps)
  };

  /// The key under which the container at depth d (0: the document) sits.
  const std::string& key_at(std::size_t d) const { return stack_[d].key; }

  void open(const YAML::Mark& mark, bool map) {
    if (stack_.size() >= static_cast<std::size_t>(kMaxYamlNesting)) {
      throw ScenarioError(source_, "", mark.line + 1, fmt::format("nested deeper than {} lists and mappings", kMaxYamlNesting));
    }
    counted(mark);
    stack_.push_back({map, true, ""});
  }
  void close() {
    stack_.pop_back();
    if (!stack_.empty() && stack_.back().map) stack_.back().at_key = true;
  }
  void value(const YAML::Mark& mark, const std::string& text) {
    if (!stack_.empty() && stack_.back().map && stack_.back().at_key) {
      stack_.back().key = text;
      stack_.back().at_key = false;
      counted_key(mark, text);
      return;
    }
    counted(mark);
    if (!stack_.empty() && stack_.back().map) stack_.back().at_key = true;
  }
  /// An element begins (a scalar or a container): robots and polygon points are counted here.
  void counted(const YAML::Mark& mark) {
    const std::size_t d = stack_.size();
    // robots: [ {...}, ... ] at the top level: depth 2 is the list.
    if (d == 2 && !stack_[1].map && key_at(0) == "robots" && ++robots_ > limits::kMaxRobots) {
      throw ScenarioError(source_, "robots", mark.line + 1,
                          fmt::format("more than {} robots: at most {} are accepted", limits::kMaxRobots, limits::kMaxRobots));
    }
    // obstacles: [ {polygon: [[x, y], ...]}, ... ]: a point of a polygon at depth 4.
    if (d == 4 && key_at(0) == "obstacles" && key_at(2) == "polygon" && !stack_[3].map) add(mark, 1);
  }
  void counted_key(const YAML::Mark& mark, const std::string& key) {
    // An obstacle's own key (depth 3: document, list, obstacle): a rectangle counts 4, a circle 32.
    if (stack_.size() == 3 && key_at(0) == "obstacles") {
      if (key == "rectangle") add(mark, 4);
      if (key == "circle") add(mark, 32);
    }
  }
  void add(const YAML::Mark& mark, std::size_t vertices) {
    vertices_ += vertices;
    if (vertices_ > limits::kMaxObstacleVertices) {
      throw ScenarioError(source_, "obstacles", mark.line + 1,
                          fmt::format("more than {} vertices in all (a rectangle counts 4, a circle 32): at most {} are "
                                      "accepted",
                                      limits::kMaxObstacleVertices, limits::kMaxObstacleVertices));
    }
  }

  std::string source_;
  std::vector<Frame> stack_;
  std::size_t robots_ = 0, vertices_ = 0;
};

}  // namespace

void precount(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  Counter counter(source);
  parser.HandleNextDocument(counter);
}

}  // namespace cpsm::detail
