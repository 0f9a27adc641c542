#include "fleet/scenario/scenario_loader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <unordered_set>

#include "fleet/scenario/scenario_limits.hpp"
#include "fleet/scenario/scenario_validation.hpp"

namespace fleet {

namespace {

constexpr double kNoMax = std::numeric_limits<double>::infinity();

enum class Range { Any, Positive, NonNegative };

/// What a number may be: its sign, and at most `max` (in `unit`).
struct Limit {
  Range range = Range::Any;
  double max = kNoMax;
  const char* unit = "";
};

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// User text quoted in a message, cut short: a scalar may be megabytes long.
std::string quote(const std::string& text) {
  constexpr std::size_t kMax = 40;
  return text.size() <= kMax ? text : text.substr(0, kMax) + "...";
}

// Spellings of NaN and infinity, YAML's (.nan, .inf) and others (NaN, inf, ...).
bool non_finite_word(const std::string& text) {
  std::string t;
  for (char c : text) t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
  return t == ".nan" || t == "nan" || t == ".inf" || t == "inf" || t == "infinity";
}

// A YAML document as a compact tree built from yaml-cpp's parse events: nodes in
// one array, scalars in one string. YAML::Node costs about 50 bytes of memory per
// byte of text and twice the parse time (a 17 MB file: 0.9 GB, 5 s); this takes
// about 4 bytes per byte. Aliases share the anchored node, as in YAML::Node.
class YamlTree : public YAML::EventHandler {
 public:
  enum class Kind : std::uint8_t { Undefined, Null, Scalar, Sequence, Map };

 private:
  struct Item {
    Kind kind = Kind::Undefined;
    bool complete = false;
    SourceMark mark;
    std::uint32_t first = 0, count = 0;  ///< children_[first, first + count)
    std::size_t text = 0;
    std::uint32_t length = 0;
  };

 public:

  /// A read-only view of one node (undefined when looked up and absent).
  class Node {
   public:
    Node() = default;
    explicit operator bool() const { return tree_ != nullptr; }
    bool IsMap() const { return kind() == Kind::Map; }
    bool IsSequence() const { return kind() == Kind::Sequence; }
    bool IsScalar() const { return kind() == Kind::Scalar; }
    SourceMark mark() const { return tree_ ? item().mark : SourceMark{}; }
    std::string_view scalar() const {
      return IsScalar() ? std::string_view(tree_->text_).substr(item().text, item().length) : std::string_view();
    }
    /// Elements of a sequence; key/value pairs of a map.
    std::size_t size() const {
      if (!tree_) return 0;
      return IsMap() ? item().count / 2 : IsSequence() ? item().count : 0;
    }
    Node operator[](std::size_t i) const { return IsSequence() && i < size() ? child(i) : Node(); }
    Node key(std::size_t i) const { return child(2 * i); }
    Node value(std::size_t i) const { return child(2 * i + 1); }
    /// The value of the first key equal to `k` (duplicates are refused elsewhere).
    Node operator[](std::string_view k) const {
      for (std::size_t i = 0; i < size(); ++i)
        if (key(i).IsScalar() && key(i).scalar() == k) return value(i);
      return {};
    }

   private:
    friend class YamlTree;
    Node(const YamlTree* tree, std::uint32_t index) : tree_(tree), index_(index) {}
    const Item& item() const { return tree_->items_[index_]; }
    Kind kind() const { return tree_ ? item().kind : Kind::Undefined; }
    Node child(std::size_t i) const { return {tree_, tree_->children_[item().first + i]}; }
    const YamlTree* tree_ = nullptr;
    std::uint32_t index_ = 0;
  };

  /// Parses the first document; throws YAML::Exception (with its mark) when
  /// malformed, or when there is more than one document.
  Node parse(const std::string& text) {
    std::istringstream in(text);
    YAML::Parser parser(in);
    if (!parser.HandleNextDocument(*this) || !root_) return {};
    if (parser.HandleNextDocument(*this))
      throw YAML::ParserException(YAML::Mark::null_mark(), "more than one document");
    return {this, *root_};
  }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t anchor) override { add(Kind::Null, m, anchor); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    // An alias inside the node it names would make the tree a cycle.
    if (it == anchors_.end() || !items_[it->second].complete)
      throw YAML::ParserException(m, "alias to an unknown or enclosing anchor");
    attach(it->second);
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor, const std::string& value) override {
    const std::uint32_t i = add(Kind::Scalar, m, anchor);
    items_[i].text = text_.size();
    items_[i].length = static_cast<std::uint32_t>(value.size());
    text_ += value;
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(Kind::Sequence, m, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(Kind::Map, m, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  std::uint32_t add(Kind kind, const YAML::Mark& m, YAML::anchor_t anchor) {
    const auto i = static_cast<std::uint32_t>(items_.size());
    Item item;
    item.kind = kind;
    item.complete = kind != Kind::Sequence && kind != Kind::Map;
    item.mark = {m.line + 1, m.column + 1};
    items_.push_back(item);
    if (anchor != YAML::NullAnchor) anchors_[anchor] = i;
    attach(i);
    return i;
  }
  void attach(std::uint32_t i) {
    if (open_.empty()) {
      if (!root_) root_ = i;
    } else {
      pending_.push_back(i);
    }
  }
  void open(Kind kind, const YAML::Mark& m, YAML::anchor_t anchor) {
    const std::uint32_t i = add(kind, m, anchor);
    open_.push_back({i, pending_.size()});
  }
  // A container's children are contiguous in children_, written when it closes.
  void close() {
    const auto [i, from] = open_.back();
    open_.pop_back();
    items_[i].first = static_cast<std::uint32_t>(children_.size());
    items_[i].count = static_cast<std::uint32_t>(pending_.size() - from);
    children_.insert(children_.end(), pending_.begin() + static_cast<std::ptrdiff_t>(from), pending_.end());
    pending_.resize(from);
    items_[i].complete = true;
  }

  std::vector<Item> items_;
  std::vector<std::uint32_t> children_;
  std::string text_;
  std::vector<std::pair<std::uint32_t, std::size_t>> open_;  ///< open containers, where their children start
  std::vector<std::uint32_t> pending_;                       ///< children of the open containers
  std::map<YAML::anchor_t, std::uint32_t> anchors_;
  std::optional<std::uint32_t> root_;
};

using Node = YamlTree::Node;

SourceMark mark_of(const Node& n) { return n.mark(); }

enum class Number { Ok, NotANumber, NotFinite, OutOfRange };

// Decimal numbers as YAML writes them ("1", "-2.5", "1e-3", ".5"), in any locale.
Number parse_double(std::string_view text, double& v) {
  if (non_finite_word(std::string(text.substr(0, 16)))) return Number::NotFinite;
  if (!text.empty() && text[0] == '+') text.remove_prefix(1);
  if (text.empty() || text[0] == '+' || text[0] == ' ') return Number::NotANumber;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v, std::chars_format::general);
  if (end != text.data() + text.size()) return Number::NotANumber;
  if (ec == std::errc::result_out_of_range) {
    // Both overflow and underflow land here; an underflow is just a tiny number.
    const double approx = std::strtod(std::string(text).c_str(), nullptr);
    if (std::isinf(approx)) return Number::OutOfRange;
    v = approx;
    return Number::Ok;
  }
  if (ec != std::errc()) return Number::NotANumber;
  return std::isfinite(v) ? Number::Ok : Number::NotFinite;
}

// Walks the YAML tree, collecting every problem instead of stopping at the first.
class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  Scenario parse(const Node& root);
  std::vector<ScenarioProblem>& problems() { return problems_; }

 private:
  void problem(const Node& at, const std::string& path, const std::string& what) {
    std::string where = source_;
    const SourceMark m = mark_of(at);
    if (m.line > 0) where += ":" + std::to_string(m.line) + ":" + std::to_string(m.column);
    problems_.push_back({where, path, what});
  }

  // Also refuses duplicate keys, which yaml-cpp keeps (and lookups then see only
  // the first): a file that says a value twice is ambiguous.
  bool map(const Node& n, const std::string& path, std::initializer_list<const char*> allowed) {
    if (!n.IsMap()) {
      problem(n, path, "must be a mapping");
      return false;
    }
    std::map<std::string, SourceMark> seen;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const Node k = n.key(i);
      const std::string key(k.scalar());
      const SourceMark m = mark_of(k);
      const auto [first, inserted] = seen.emplace(key, m);
      if (!inserted) {
        problem(k, join(path, quote(key)),
                "duplicate key (first given at line " + std::to_string(first->second.line) + ":" +
                    std::to_string(first->second.column) + ")");
        continue;
      }
      bool known = false;
      for (const char* a : allowed) known |= key == a;
      if (!known) {
        std::string names;
        for (const char* a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
        problem(k, join(path, quote(key)), "unknown key (expected one of: " + names + ")");
      }
    }
    return true;
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  std::optional<double> number(const Node& parent, const std::string& key,
                               const std::string& path, Limit limit, bool required) {
    const Node n = parent[key];
    const std::string p = join(path, key);
    if (!n) {
      if (required) problem(parent, p, "missing required field");
      return std::nullopt;
    }
    return scalar_number(n, p, limit);
  }

  std::optional<double> scalar_number(const Node& n, const std::string& p, Limit limit) {
    double v = 0.0;
    if (!n.IsScalar()) {
      problem(n, p, "must be a number");
      return std::nullopt;
    }
    const std::string text(n.scalar());
    switch (parse_double(text, v)) {
      case Number::Ok: break;
      case Number::NotFinite:
        problem(n, p, "not finite, got " + quote(text) + " (numbers must be finite)");
        return std::nullopt;
      case Number::OutOfRange:
        problem(n, p, "out of range, got " + quote(text) + " (beyond the largest double, about 1.8e308)");
        return std::nullopt;
      case Number::NotANumber:
        problem(n, p, "must be a number, got " + quote(text));
        return std::nullopt;
    }
    if (limit.range == Range::Positive && !(v > 0.0)) {
      problem(n, p, "must be > 0, got " + quote(text));
      return std::nullopt;
    }
    if (limit.range == Range::NonNegative && v < 0.0) {
      problem(n, p, "must be >= 0, got " + quote(text));
      return std::nullopt;
    }
    if (v > limit.max) {
      problem(n, p, "out of range, got " + quote(text) + " (at most " + fmt(limit.max) + limit.unit + ")");
      return std::nullopt;
    }
    return v;
  }

  void set(double& out, const Node& parent, const std::string& key, const std::string& path,
           Limit limit, bool required = false) {
    if (auto v = number(parent, key, path, limit, required)) out = *v;
  }

  std::optional<Vec2> point(const Node& n, const std::string& p) {
    if (!n.IsSequence() || n.size() != 2) {
      problem(n, p, "must be a point [x, y]");
      return std::nullopt;
    }
    auto x = coordinate(n[0], p + "[0]");
    auto y = coordinate(n[1], p + "[1]");
    if (!x || !y) return std::nullopt;
    return Vec2(*x, *y);
  }

  std::optional<double> coordinate(const Node& n, const std::string& p) {
    auto v = scalar_number(n, p, {});
    if (v && std::abs(*v) > limits::kMaxCoordinate) {
      problem(n, p, "out of range, got " + quote(std::string(n.scalar())) + " (coordinates are within +-" +
                        fmt(limits::kMaxCoordinate) + " m)");
      return std::nullopt;
    }
    return v;
  }

  std::optional<Vec2> point(const Node& parent, const std::string& key,
                            const std::string& path, bool required, SourceMark* mark = nullptr) {
    const Node n = parent[key];
    if (!n) {
      if (required) problem(parent, join(path, key), "missing required field");
      return std::nullopt;
    }
    if (mark) *mark = mark_of(n);
    return point(n, join(path, key));
  }

  std::string text(const Node& parent, const std::string& key, const std::string& path,
                   bool required) {
    const Node n = parent[key];
    if (!n) {
      if (required) problem(parent, join(path, key), "missing required field");
      return {};
    }
    if (!n.IsScalar()) {
      problem(n, join(path, key), "must be a string");
      return {};
    }
    return std::string(n.scalar());
  }

  void world(const Node& n, Scenario& s);
  std::optional<WallSpec> wall(const Node& n, const std::string& path, std::size_t index);
  void agents(const Node& n, const Node& defaults, Scenario& s);
  void controller(const Node& n, ControllerParams& c);
  void run(const Node& n, RunLimits& r);

  std::string source_;
  std::vector<ScenarioProblem> problems_;
  std::size_t vertices_ = 0;  ///< polygon vertices so far, against kMaxTotalVertices
};

Scenario Parser::parse(const Node& root) {
  Scenario s;
  s.source = source_;
  if (!map(root, "", {"name", "description", "world", "agents", "agent_defaults", "controller",
                      "run"}))
    return s;
  s.name = text(root, "name", "", true);
  if (root["name"] && root["name"].IsScalar()) {
    if (s.name.size() > limits::kMaxNameLength)
      problem(root["name"], "name", "out of range: at most " + std::to_string(limits::kMaxNameLength) +
                                        " characters, got " + std::to_string(s.name.size()));
    else if (!limits::valid_name(s.name))
      problem(root["name"], "name", limits::kNameRule);
  }
  s.description = text(root, "description", "", false);
  if (root["world"])
    world(root["world"], s);
  else
    problem(root, "world", "missing required field");
  if (root["agents"])
    agents(root["agents"], root["agent_defaults"], s);
  else
    problem(root, "agents", "missing required field");
  if (root["controller"]) {
    controller(root["controller"], s.controller);
    if (root["controller"].IsMap()) s.marks.dt = mark_of(root["controller"]["dt"]);
  }
  if (root["run"]) {
    run(root["run"], s.run);
    if (root["run"].IsMap()) s.marks.time_limit = mark_of(root["run"]["time_limit"]);
  }
  return s;
}

void Parser::world(const Node& n, Scenario& s) {
  WorldSpec& w = s.world;
  if (!map(n, "world", {"bounds", "walls"})) return;
  const Node b = n["bounds"];
  if (!b) {
    problem(n, "world.bounds", "missing required field");
  } else if (map(b, "world.bounds", {"min", "max"})) {
    s.marks.bounds = mark_of(b);
    auto lo = point(b, "min", "world.bounds", true);
    auto hi = point(b, "max", "world.bounds", true);
    if (lo && hi) {
      if (!(lo->x() < hi->x() && lo->y() < hi->y()))
        problem(b, "world.bounds", "min must be below max on both axes");
      w.bounds = {*lo, *hi};
    }
  }
  const Node walls = n["walls"];
  if (!walls) return;
  if (!walls.IsSequence()) {
    problem(walls, "world.walls", "must be a list");
    return;
  }
  // Counted before walking, so that a huge list costs nothing more.
  if (walls.size() > limits::kMaxWalls) {
    problem(walls, "world.walls", "out of range: at most " + std::to_string(limits::kMaxWalls) +
                                      " walls, got " + std::to_string(walls.size()));
    return;
  }
  for (std::size_t i = 0; i < walls.size(); ++i) {
    if (auto ws = wall(walls[i], "world.walls[" + std::to_string(i) + "]", i)) {
      w.walls.push_back(std::move(*ws));
      s.marks.walls.push_back(mark_of(walls[i]));
    }
  }
}

std::optional<WallSpec> Parser::wall(const Node& n, const std::string& path,
                                     std::size_t index) {
  if (!map(n, path, {"name", "from", "to", "thickness", "polygon"})) return std::nullopt;
  WallSpec ws;
  ws.name = text(n, "name", path, false);
  if (ws.name.size() > limits::kMaxWallNameLength || !limits::printable(ws.name)) {
    problem(n["name"], path + ".name",
            "must be printable and at most " + std::to_string(limits::kMaxWallNameLength) + " characters");
    return std::nullopt;
  }
  if (ws.name.empty()) ws.name = "walls[" + std::to_string(index) + "]";
  const std::string where = path + (n["name"] ? " ('" + ws.name + "')" : "");
  const bool is_polygon = static_cast<bool>(n["polygon"]);
  const bool is_segment = n["from"] || n["to"] || n["thickness"];
  if (is_polygon == is_segment) {
    problem(n, where, "give either 'polygon' or 'from'/'to'/'thickness'");
    return std::nullopt;
  }
  if (is_segment) {
    auto a = point(n, "from", where, true);
    auto b = point(n, "to", where, true);
    auto t = number(n, "thickness", where, {Range::Positive, limits::kMaxWorldSide, " m"}, true);
    if (!a || !b || !t) return std::nullopt;
    if ((*a - *b).norm() <= 0.0) {
      problem(n, where, "'from' and 'to' are the same point");
      return std::nullopt;
    }
    ws.shape = Polygon::thick_segment(*a, *b, *t);
    return ws;
  }
  const Node poly = n["polygon"];
  if (!poly.IsSequence() || poly.size() < 3) {
    problem(poly, where + ".polygon", "must be a list of at least 3 points");
    return std::nullopt;
  }
  // The simplicity check is quadratic in the vertices: bound them before it runs.
  if (poly.size() > limits::kMaxPolygonVertices) {
    problem(poly, where + ".polygon", "out of range: at most " + std::to_string(limits::kMaxPolygonVertices) +
                                          " points, got " + std::to_string(poly.size()));
    return std::nullopt;
  }
  vertices_ += poly.size();
  if (vertices_ > limits::kMaxTotalVertices) {
    problem(poly, where + ".polygon", "out of range: the walls have more than " +
                                          std::to_string(limits::kMaxTotalVertices) + " points in all");
    return std::nullopt;
  }
  std::vector<Vec2> vertices;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    auto v = point(poly[k], where + ".polygon[" + std::to_string(k) + "]");
    if (!v) return std::nullopt;
    vertices.push_back(*v);
  }
  if (!is_simple(vertices) || std::abs(signed_area2(vertices)) <= 1e-12) {
    problem(poly, where + ".polygon", "must be a simple polygon with non-zero area");
    return std::nullopt;
  }
  ws.shape = Polygon(std::move(vertices));
  return ws;
}

void Parser::agents(const Node& n, const Node& defaults_node, Scenario& s) {
  const Limit radius{Range::Positive, limits::kMaxRadius, " m"};
  const Limit accel{Range::Positive, limits::kMaxAccel, " m/s^2"};
  const Limit speed{Range::Positive, limits::kMaxSpeed, " m/s"};
  AgentSpec defaults;
  if (defaults_node && map(defaults_node, "agent_defaults", {"radius", "max_accel", "max_speed"})) {
    set(defaults.radius, defaults_node, "radius", "agent_defaults", radius);
    set(defaults.max_accel, defaults_node, "max_accel", "agent_defaults", accel);
    set(defaults.max_speed, defaults_node, "max_speed", "agent_defaults", speed);
  }
  if (!n.IsSequence() || n.size() == 0) {
    problem(n, "agents", "must be a non-empty list");
    return;
  }
  if (n.size() > limits::kMaxAgents) {
    problem(n, "agents", "out of range: at most " + std::to_string(limits::kMaxAgents) + " agents, got " +
                             std::to_string(n.size()));
    return;
  }
  std::unordered_set<std::string> seen;
  seen.reserve(n.size());
  s.agents.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const Node a = n[i];
    std::string path = "agents[" + std::to_string(i) + "]";
    if (!a.IsMap()) {
      problem(a, path, "must be a mapping");
      continue;
    }
    AgentSpec spec = defaults;
    spec.id = text(a, "id", path, true);
    if (!spec.id.empty()) {
      if (spec.id.size() > limits::kMaxIdLength) {
        problem(a["id"], path + ".id", "out of range: at most " + std::to_string(limits::kMaxIdLength) +
                                           " characters, got " + std::to_string(spec.id.size()));
      } else if (!limits::valid_id(spec.id)) {
        problem(a["id"], path + ".id", limits::kIdRule);
      } else {
        if (!seen.insert(spec.id).second) problem(a["id"], path, "duplicate agent id '" + spec.id + "'");
        path += " (id '" + spec.id + "')";
      }
    } else if (a["id"]) {
      problem(a["id"], path + ".id", "must not be empty");
    }
    map(a, path, {"id", "start", "goal", "radius", "max_accel", "max_speed"});
    SourceMark start_mark, goal_mark;
    auto start = point(a, "start", path, true, &start_mark);
    auto goal = point(a, "goal", path, true, &goal_mark);
    set(spec.radius, a, "radius", path, radius);
    set(spec.max_accel, a, "max_accel", path, accel);
    set(spec.max_speed, a, "max_speed", path, speed);
    if (start) spec.start = *start;
    if (goal) spec.goal = *goal;
    s.agents.push_back(spec);
    s.marks.agents.push_back(mark_of(a));
    s.marks.starts.push_back(start_mark);
    s.marks.goals.push_back(goal_mark);
  }
}

void Parser::controller(const Node& n, ControllerParams& c) {
  const std::string p = "controller";
  if (!map(n, p, {"dt", "barrier_gain", "perturbation_radius", "pseudo_goal_timeout",
                  "goal_tolerance", "planner_margin", "planner_time_limit", "deadlock"}))
    return;
  const Limit length{Range::Positive, limits::kMaxWorldSide, " m"};
  const Limit duration{Range::Positive, limits::kMaxDuration, " s"};
  if (auto dt = number(n, "dt", p, {Range::Positive, limits::kMaxDt, " s"}, false)) {
    if (*dt < limits::kMinDt)
      problem(n["dt"], p + ".dt", "out of range, got " + quote(std::string(n["dt"].scalar())) + " (at least " +
                                      fmt(limits::kMinDt) + " s)");
    else
      c.dt = *dt;
  }
  set(c.barrier_gain, n, "barrier_gain", p, {Range::Positive, limits::kMaxBarrierGain, ""});
  set(c.perturbation_radius, n, "perturbation_radius", p, length);
  set(c.pseudo_goal_timeout, n, "pseudo_goal_timeout", p, duration);
  set(c.goal_tolerance, n, "goal_tolerance", p, length);
  set(c.planner_margin, n, "planner_margin", p, {Range::NonNegative, limits::kMaxWorldSide, " m"});
  set(c.planner_time_limit, n, "planner_time_limit", p, {Range::Positive, limits::kMaxPlannerTime, " s"});
  const Node d = n["deadlock"];
  const std::string dp = p + ".deadlock";
  if (d && map(d, dp, {"control_threshold", "speed_threshold", "hold_time"})) {
    set(c.deadlock.control_threshold, d, "control_threshold", dp, {Range::Positive, limits::kMaxAccel, " m/s^2"});
    set(c.deadlock.speed_threshold, d, "speed_threshold", dp, {Range::Positive, limits::kMaxSpeed, " m/s"});
    set(c.deadlock.hold_time, d, "hold_time", dp, {Range::NonNegative, limits::kMaxDuration, " s"});
  }
}

void Parser::run(const Node& n, RunLimits& r) {
  if (!map(n, "run", {"time_limit", "seed"})) return;
  set(r.time_limit, n, "time_limit", "run", {Range::Positive, limits::kMaxDuration, " s"});
  if (const Node s = n["seed"]) {
    std::uint64_t seed = 0;
    std::string_view t = s.scalar();
    if (!t.empty() && t[0] == '+') t.remove_prefix(1);
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), seed);
    if (!s.IsScalar() || t.empty() || ec != std::errc() || end != t.data() + t.size())
      problem(s, "run.seed", "must be a non-negative integer below 2^64, got " + quote(std::string(s.scalar())));
    else
      r.seed = seed;
  }
}

std::string too_large(std::size_t bytes) {
  return "file too large: " + std::to_string(bytes) + " bytes, the limit is " +
         std::to_string(limits::kMaxFileBytes) + " bytes (" + std::to_string(limits::kMaxFileBytes >> 20) +
         " MiB)";
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  if (yaml_text.size() > limits::kMaxFileBytes) throw ScenarioError({{source, "", too_large(yaml_text.size())}});
  YamlTree tree;
  Node root;
  try {
    root = tree.parse(yaml_text);
  } catch (const YAML::DeepRecursion& e) {
    throw ScenarioError({{source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1),
                          "", "malformed YAML: nested more than " + std::to_string(e.depth()) + " levels deep"}});
  } catch (const YAML::Exception& e) {
    const std::string where =
        e.mark.is_null() ? source : source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
    throw ScenarioError({{where, "", "malformed YAML: " + e.msg}});
  }
  Parser parser(source);
  Scenario s = parser.parse(root);
  if (!parser.problems().empty()) throw ScenarioError(std::move(parser.problems()));
  // The limits on the whole (world extent, ticks): the fields are each fine by now.
  auto problems = find_limit_problems(s);
  if (!problems.empty()) throw ScenarioError(std::move(problems));
  return s;
}

std::string read_scenario_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ScenarioError({{path, "", "cannot read file: is a directory"}});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError({{path, "", "cannot open file"}});
  // Refused before reading when the size is known; a pipe, or a file that grows,
  // is read only up to one byte past the limit.
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end > 0 && static_cast<std::uint64_t>(end) > limits::kMaxFileBytes)
    throw ScenarioError({{path, "", too_large(static_cast<std::size_t>(end))}});
  in.clear();
  in.seekg(0, std::ios::beg);
  std::string text;
  char chunk[1 << 16];
  while (text.size() <= limits::kMaxFileBytes && in.read(chunk, sizeof chunk).gcount() > 0)
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw ScenarioError({{path, "", "cannot read file"}});
  if (text.size() > limits::kMaxFileBytes)
    throw ScenarioError({{path, "", "file too large: more than " + std::to_string(limits::kMaxFileBytes) +
                                        " bytes (" + std::to_string(limits::kMaxFileBytes >> 20) + " MiB)"}});
  return text;
}

Scenario load_scenario(const std::string& path, const ValidationOptions& options) {
  Scenario s = parse_scenario(read_scenario_file(path), path);
  validate_scenario(s, options);
  return s;
}

}  // namespace fleet
