// Tests of the trajectory CSV and SVG picture writers (fleet/report).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fleet/report/svg_picture.hpp"
#include "fleet/report/trajectory_csv.hpp"

using fleet::AgentMode;
using fleet::AgentTrack;
using fleet::PseudoGoalEvent;
using fleet::RunRecord;
using fleet::Scenario;
using fleet::Vec2;

namespace {

const char* const kOddId = "a<&\"b";

// Two agents, 3 ticks, dt = 0.25 (exact in binary). "a1" moves up and right; the
// second (id needing escaping and CSV quoting) moves down-left and has a pseudo-goal.
RunRecord small_record() {
  RunRecord r;
  r.scenario = "tiny";
  r.controller = "spgp";
  r.seed = 42;
  r.dt = 0.25;
  r.ticks = 3;

  AgentTrack a;
  a.id = "a1";
  a.position = {Vec2(0.0, 0.0), Vec2(0.5, 1.0), Vec2(1.0, 2.0), Vec2(1.5, 3.0)};
  a.velocity = {Vec2(0.0, 0.0), Vec2(2.0, 4.0), Vec2(2.0, 4.0), Vec2(0.0, 0.0)};
  a.control = {Vec2(8.0, 16.0), Vec2(0.5, -0.25), Vec2(-8.0, -16.0)};
  a.nominal = {Vec2(8.0, 16.0), Vec2(1.0, 0.125), Vec2(-8.0, -16.0)};
  a.mode = {AgentMode::Navigating, AgentMode::Navigating, AgentMode::Arrived};
  a.goal = Vec2(1.5, 3.0);
  a.radius = 0.2;
  a.arrival_time = 0.75;

  AgentTrack b;
  b.id = kOddId;
  b.position = {Vec2(4.0, 3.0), Vec2(3.75, 2.5), Vec2(3.5, 2.0), Vec2(3.25, 1.5)};
  b.velocity = {Vec2(0.0, 0.0), Vec2(-1.0, -2.0), Vec2(-1.0, -2.0), Vec2(-1.0, -2.0)};
  b.control = {Vec2(-4.0, -8.0), Vec2(0.0, 0.0), Vec2(0.0, 0.0)};
  b.nominal = {Vec2(-4.0, -8.0), Vec2(0.0, -1.0), Vec2(0.0, 0.0)};
  b.mode = {AgentMode::Navigating, AgentMode::Perturbing, AgentMode::Perturbing};
  b.goal = Vec2(2.0, 0.5);
  b.radius = 0.25;
  PseudoGoalEvent e;
  e.time = 0.5;
  e.from = Vec2(3.5, 2.0);
  e.pseudo_goal = Vec2(2.5, 2.5);
  b.pseudo_goals.push_back(e);

  r.agents = {a, b};
  r.stats.resize(3);
  r.deadlocks_detected = 1;
  return r;
}

Scenario small_scenario() {
  Scenario s;
  s.name = "tiny <&> \"quoted\"";
  s.world.bounds.min = Vec2(-1.0, -1.0);
  s.world.bounds.max = Vec2(5.0, 4.0);
  fleet::WallSpec w;
  w.name = "wall \"A\" & <1>";
  w.shape = fleet::Polygon({Vec2(2.0, 3.0), Vec2(2.5, 3.0), Vec2(2.5, 3.5), Vec2(2.0, 3.5)});
  s.world.walls.push_back(w);
  return s;
}

std::string csv_of(const RunRecord& r) {
  std::ostringstream out;
  fleet::write_trajectory_csv(r, out);
  return out.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::string cur;
  for (char c : text) {
    if (c == '\n') {
      lines.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

// RFC 4180 fields of one line (no embedded newlines in these tests).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::size_t count_of(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + 1)) {
    ++n;
  }
  return n;
}

std::string temp_path(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  std::string base = (dir && *dir) ? dir : "/tmp";
  return base + "/fleet_report_test_" + name;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- a tiny XML well-formedness checker -------------------------------------------

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' ||
         c == '.';
}

// Every '&' in [b, e) must start a known entity or a character reference; no '<'.
bool valid_char_data(const std::string& s, std::size_t b, std::size_t e, bool in_attr,
                     std::string* why) {
  for (std::size_t i = b; i < e; ++i) {
    if (s[i] == '<') {
      *why = "raw '<' in " + std::string(in_attr ? "attribute" : "text") + " at " +
             std::to_string(i);
      return false;
    }
    if (s[i] == '&') {
      const std::size_t semi = s.find(';', i);
      if (semi == std::string::npos || semi >= e) {
        *why = "unterminated entity at " + std::to_string(i);
        return false;
      }
      const std::string ent = s.substr(i + 1, semi - i - 1);
      const bool ok = ent == "amp" || ent == "lt" || ent == "gt" || ent == "quot" ||
                      ent == "apos" || (ent.size() > 1 && ent[0] == '#');
      if (!ok) {
        *why = "unknown entity '&" + ent + ";'";
        return false;
      }
    }
  }
  return true;
}

// Balanced, properly nested tags, quoted attributes, valid entities, one root element.
bool well_formed_xml(const std::string& s, std::string* why) {
  std::vector<std::string> stack;
  std::size_t roots = 0;
  std::size_t i = 0;
  if (s.compare(0, 5, "<?xml") == 0) {
    i = s.find("?>");
    if (i == std::string::npos) return *why = "unterminated XML declaration", false;
    i += 2;
  }
  while (i < s.size()) {
    if (s[i] != '<') {
      const std::size_t next = s.find('<', i);
      const std::size_t end = next == std::string::npos ? s.size() : next;
      if (stack.empty()) {
        for (std::size_t k = i; k < end; ++k) {
          if (!std::isspace(static_cast<unsigned char>(s[k]))) {
            return *why = "text outside the root element", false;
          }
        }
      }
      if (!valid_char_data(s, i, end, false, why)) return false;
      i = end;
      continue;
    }
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t end = s.find("-->", i + 4);
      if (end == std::string::npos) return *why = "unterminated comment", false;
      i = end + 3;
      continue;
    }
    const bool closing = i + 1 < s.size() && s[i + 1] == '/';
    std::size_t p = i + (closing ? 2 : 1);
    const std::size_t name_begin = p;
    while (p < s.size() && is_name_char(s[p])) ++p;
    const std::string name = s.substr(name_begin, p - name_begin);
    if (name.empty()) return *why = "empty tag name at " + std::to_string(i), false;
    if (closing) {
      while (p < s.size() && std::isspace(static_cast<unsigned char>(s[p]))) ++p;
      if (p >= s.size() || s[p] != '>') return *why = "bad closing tag </" + name, false;
      if (stack.empty() || stack.back() != name) {
        return *why = "mismatched </" + name + ">", false;
      }
      stack.pop_back();
      i = p + 1;
      continue;
    }
    // Attributes.
    bool self_closing = false;
    std::vector<std::string> seen;
    while (true) {
      while (p < s.size() && std::isspace(static_cast<unsigned char>(s[p]))) ++p;
      if (p >= s.size()) return *why = "unterminated tag <" + name, false;
      if (s[p] == '>') {
        ++p;
        break;
      }
      if (s[p] == '/') {
        if (p + 1 >= s.size() || s[p + 1] != '>') return *why = "stray '/' in <" + name, false;
        self_closing = true;
        p += 2;
        break;
      }
      const std::size_t an = p;
      while (p < s.size() && is_name_char(s[p])) ++p;
      const std::string attr = s.substr(an, p - an);
      if (attr.empty()) return *why = "bad attribute in <" + name, false;
      for (const std::string& a : seen) {
        if (a == attr) return *why = "duplicate attribute " + attr, false;
      }
      seen.push_back(attr);
      if (p >= s.size() || s[p] != '=') return *why = "attribute without '=': " + attr, false;
      ++p;
      if (p >= s.size() || (s[p] != '"' && s[p] != '\'')) {
        return *why = "unquoted attribute " + attr, false;
      }
      const char q = s[p++];
      const std::size_t vend = s.find(q, p);
      if (vend == std::string::npos) return *why = "unterminated attribute " + attr, false;
      if (!valid_char_data(s, p, vend, true, why)) return false;
      p = vend + 1;
    }
    if (stack.empty()) ++roots;
    if (!self_closing) stack.push_back(name);
    i = p;
  }
  if (!stack.empty()) return *why = "unclosed <" + stack.back() + ">", false;
  if (roots != 1) return *why = std::to_string(roots) + " root elements", false;
  return true;
}

// ---- SVG element helpers --------------------------------------------------------

// The opening tags "<tag ...>" that carry class="cls".
std::vector<std::string> tags_with_class(const std::string& svg, const std::string& tag,
                                         const std::string& cls) {
  std::vector<std::string> out;
  const std::string open = "<" + tag + " ";
  for (std::size_t p = svg.find(open); p != std::string::npos; p = svg.find(open, p + 1)) {
    const std::size_t end = svg.find('>', p);
    const std::string t = svg.substr(p, end - p + 1);
    if (t.find("class=\"" + cls + "\"") != std::string::npos) out.push_back(t);
  }
  return out;
}

std::string attr_of(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t p = tag.find(key);
  if (p == std::string::npos) return {};
  const std::size_t b = p + key.size();
  return tag.substr(b, tag.find('"', b) - b);
}

double num_attr(const std::string& tag, const std::string& name) {
  const std::string v = attr_of(tag, name);
  EXPECT_FALSE(v.empty()) << name << " missing in " << tag;
  return std::strtod(v.c_str(), nullptr);
}

std::vector<Vec2> polyline_points(const std::string& tag) {
  std::vector<Vec2> pts;
  std::istringstream in(attr_of(tag, "points"));
  std::string pair;
  while (in >> pair) {
    const std::size_t comma = pair.find(',');
    pts.emplace_back(std::strtod(pair.substr(0, comma).c_str(), nullptr),
                     std::strtod(pair.substr(comma + 1).c_str(), nullptr));
  }
  return pts;
}

}  // namespace

// ---- CSV --------------------------------------------------------------------------

TEST(ReportCsv, HeaderAndRowCount) {
  const RunRecord r = small_record();
  const std::vector<std::string> lines = lines_of(csv_of(r));
  ASSERT_EQ(lines.size(), static_cast<std::size_t>((r.ticks + 1) * 2 + 1));
  EXPECT_EQ(lines[0], "t,agent,x,y,vx,vy,ux,uy,ux_nominal,uy_nominal,mode");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(csv_fields(lines[i]).size(), 11u) << "line " << i << ": " << lines[i];
  }
}

TEST(ReportCsv, ExactValuesInARow) {
  const std::vector<std::string> lines = lines_of(csv_of(small_record()));
  // Rows are ordered by tick, then agent: line 3 is k = 1, agent "a1".
  EXPECT_EQ(lines[3], "0.25,a1,0.5,1,2,4,0.5,-0.25,1,0.125,navigating");
  EXPECT_EQ(lines[4], "0.25,\"a<&\"\"b\",3.75,2.5,-1,-2,0,0,0,-1,perturbing");
  EXPECT_EQ(lines[1], "0,a1,0,0,0,0,8,16,8,16,navigating");
}

TEST(ReportCsv, FinalSampleHasEmptyControlColumns) {
  const std::vector<std::string> lines = lines_of(csv_of(small_record()));
  EXPECT_EQ(lines[7], "0.75,a1,1.5,3,0,0,,,,,");
  EXPECT_EQ(lines[8], "0.75,\"a<&\"\"b\",3.25,1.5,-1,-2,,,,,");
  const std::vector<std::string> f = csv_fields(lines[8]);
  ASSERT_EQ(f.size(), 11u);
  EXPECT_EQ(f[1], kOddId);
  for (std::size_t c = 6; c < 11; ++c) EXPECT_TRUE(f[c].empty()) << c;
  // Earlier samples do have them.
  EXPECT_FALSE(csv_fields(lines[6])[10].empty());

  // Even when a track carries a control entry for tick K, the final sample has none.
  RunRecord extra = small_record();
  extra.agents[0].control.push_back(Vec2(1.0, 1.0));
  extra.agents[0].nominal.push_back(Vec2(1.0, 1.0));
  extra.agents[0].mode.push_back(AgentMode::Braking);
  EXPECT_EQ(lines_of(csv_of(extra))[7], "0.75,a1,1.5,3,0,0,,,,,");
}

TEST(ReportCsv, QuotesOnlyWhenNeeded) {
  RunRecord r = small_record();
  r.agents[0].id = "x,y";
  r.agents[1].id = "plain_id-7";
  const std::vector<std::string> lines = lines_of(csv_of(r));
  EXPECT_EQ(lines[1].substr(0, 8), "0,\"x,y\",");
  EXPECT_EQ(lines[2].substr(0, 13), "0,plain_id-7,");
  EXPECT_EQ(csv_fields(lines[1])[1], "x,y");
}

TEST(ReportCsv, NumbersRoundTripAndStreamStateIsRestored) {
  RunRecord r = small_record();
  r.dt = 0.1;
  r.agents[0].position[1] = Vec2(1.0 / 3.0, -2.0 / 7.0);
  r.agents[0].velocity[1] = Vec2(1e-300, 12345678.901234567);
  std::ostringstream out;
  out.precision(3);
  out.setf(std::ios::fixed, std::ios::floatfield);
  fleet::write_trajectory_csv(r, out);
  EXPECT_EQ(out.precision(), 3);
  EXPECT_EQ(out.flags() & std::ios::floatfield, std::ios::fixed);

  const std::vector<std::string> f = csv_fields(lines_of(out.str())[3]);
  EXPECT_EQ(std::strtod(f[0].c_str(), nullptr), 1 * 0.1);
  EXPECT_EQ(std::strtod(f[2].c_str(), nullptr), 1.0 / 3.0);
  EXPECT_EQ(std::strtod(f[3].c_str(), nullptr), -2.0 / 7.0);
  EXPECT_EQ(std::strtod(f[4].c_str(), nullptr), 1e-300);
  EXPECT_EQ(std::strtod(f[5].c_str(), nullptr), 12345678.901234567);
  const std::vector<std::string> g = csv_fields(lines_of(out.str())[5]);
  EXPECT_EQ(std::strtod(g[0].c_str(), nullptr), 2 * 0.1);
}

TEST(ReportCsv, WritesFileAndReportsFailure) {
  const RunRecord r = small_record();
  const std::string path = temp_path("trajectory.csv");
  std::string error;
  ASSERT_TRUE(fleet::write_trajectory_csv_file(r, path, &error)) << error;
  EXPECT_EQ(read_all(path), csv_of(r));
  std::remove(path.c_str());

  EXPECT_FALSE(fleet::write_trajectory_csv_file(r, "/nonexistent-dir-xyz/t.csv", &error));
  EXPECT_NE(error.find("/nonexistent-dir-xyz/t.csv"), std::string::npos) << error;
  EXPECT_FALSE(fleet::write_trajectory_csv_file(r, "/nonexistent-dir-xyz/t.csv", nullptr));
}

// ---- SVG --------------------------------------------------------------------------

TEST(ReportXmlChecker, RejectsMalformedInput) {
  std::string why;
  EXPECT_TRUE(well_formed_xml("<?xml version=\"1.0\"?>\n<a x=\"1\"><b/>t &amp; u</a>\n", &why))
      << why;
  EXPECT_FALSE(well_formed_xml("<a><b></a></b>", &why));
  EXPECT_FALSE(well_formed_xml("<a><b></b>", &why));
  EXPECT_FALSE(well_formed_xml("<a>x < y</a>", &why));
  EXPECT_FALSE(well_formed_xml("<a>x & y</a>", &why));
  EXPECT_FALSE(well_formed_xml("<a t=\"a<b\"/>", &why));
  EXPECT_FALSE(well_formed_xml("<a t=unquoted/>", &why));
  EXPECT_FALSE(well_formed_xml("<a/><b/>", &why));
}

TEST(ReportSvg, IsWellFormedXml) {
  const std::string svg = fleet::render_svg(small_scenario(), small_record(),
                                            {{Vec2(0, 0), Vec2(1, 2.5), Vec2(1.5, 3)}, {}});
  std::string why;
  EXPECT_TRUE(well_formed_xml(svg, &why)) << why;
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
}

TEST(ReportSvg, ElementCounts) {
  Scenario s = small_scenario();
  const RunRecord r = small_record();
  std::string svg = fleet::render_svg(s, r, {});
  EXPECT_EQ(count_of(svg, "<polygon"), 1u);
  EXPECT_EQ(count_of(svg, "<polyline"), 2u);
  EXPECT_EQ(tags_with_class(svg, "polyline", "trajectory").size(), 2u);
  EXPECT_EQ(tags_with_class(svg, "circle", "start").size(), 2u);
  EXPECT_EQ(tags_with_class(svg, "circle", "final").size(), 2u);
  EXPECT_EQ(tags_with_class(svg, "path", "goal").size(), 2u);
  EXPECT_EQ(tags_with_class(svg, "text", "label").size(), 2u);
  EXPECT_EQ(tags_with_class(svg, "rect", "bounds").size(), 1u);

  s.world.walls.push_back(s.world.walls[0]);
  s.world.walls.push_back(s.world.walls[0]);
  svg = fleet::render_svg(s, r, {});
  EXPECT_EQ(count_of(svg, "<polygon"), 3u);
}

TEST(ReportSvg, PseudoGoalMarkerAndLink) {
  const RunRecord r = small_record();
  const std::string svg = fleet::render_svg(small_scenario(), r, {});
  const auto markers = tags_with_class(svg, "path", "pseudo-goal");
  const auto links = tags_with_class(svg, "line", "pseudo-goal-link");
  ASSERT_EQ(markers.size(), 1u);
  ASSERT_EQ(links.size(), 1u);
  EXPECT_FALSE(attr_of(links[0], "stroke-dasharray").empty());
  // The link joins `from` to the marker: from (3.5, 2) lies right of and below (2.5, 2.5).
  EXPECT_GT(num_attr(links[0], "x1"), num_attr(links[0], "x2"));
  EXPECT_GT(num_attr(links[0], "y1"), num_attr(links[0], "y2"));
  // The diamond is centred on the link's end.
  const std::string d = attr_of(markers[0], "d");
  std::istringstream in(d);
  std::string m;
  double top_x = 0, top_y = 0;
  in >> m >> top_x >> top_y;
  EXPECT_EQ(m, "M");
  EXPECT_NEAR(top_x, num_attr(links[0], "x2"), 1e-9);
  EXPECT_LT(top_y, num_attr(links[0], "y2"));

  RunRecord none = r;
  none.agents[1].pseudo_goals.clear();
  const std::string svg2 = fleet::render_svg(small_scenario(), none, {});
  EXPECT_TRUE(tags_with_class(svg2, "path", "pseudo-goal").empty());
  EXPECT_TRUE(tags_with_class(svg2, "line", "pseudo-goal-link").empty());
}

TEST(ReportSvg, EscapesIdsAndNames) {
  const std::string svg = fleet::render_svg(small_scenario(), small_record(), {});
  EXPECT_EQ(svg.find("a<&"), std::string::npos);
  EXPECT_EQ(svg.find("<&>"), std::string::npos);
  EXPECT_NE(svg.find(">a&lt;&amp;&quot;b</text>"), std::string::npos);
  EXPECT_NE(svg.find("data-agent=\"a&lt;&amp;&quot;b\""), std::string::npos);
  EXPECT_NE(svg.find("tiny &lt;&amp;&gt; &quot;quoted&quot;"), std::string::npos);
  EXPECT_NE(svg.find("<title>wall &quot;A&quot; &amp; &lt;1&gt;</title>"), std::string::npos);
  std::string why;
  EXPECT_TRUE(well_formed_xml(svg, &why)) << why;
}

TEST(ReportSvg, TitleAndLegend) {
  const std::string svg = fleet::render_svg(small_scenario(), small_record(), {});
  const std::size_t b = svg.find("<title>");
  ASSERT_NE(b, std::string::npos);
  const std::string title = svg.substr(b, svg.find("</title>", b) - b);
  EXPECT_NE(title.find("tiny &lt;&amp;&gt;"), std::string::npos);
  EXPECT_NE(title.find("spgp"), std::string::npos);
  EXPECT_NE(title.find("42"), std::string::npos);
  const std::size_t legend = svg.find("<g class=\"legend\">");
  ASSERT_NE(legend, std::string::npos);
  const std::string lg = svg.substr(legend);
  EXPECT_NE(lg.find(">a1</text>"), std::string::npos);
  EXPECT_NE(lg.find(">a&lt;&amp;&quot;b</text>"), std::string::npos);
  EXPECT_NE(lg.find("pseudo-goal"), std::string::npos);
  EXPECT_NE(lg.find("nominal path"), std::string::npos);
  // Distinct colours, the same in the legend as on the trajectory.
  const auto traj = tags_with_class(svg, "polyline", "trajectory");
  ASSERT_EQ(traj.size(), 2u);
  const auto groups = tags_with_class(svg, "g", "agent");
  ASSERT_EQ(groups.size(), 2u);
  const std::string c0 = attr_of(groups[0], "stroke");
  const std::string c1 = attr_of(groups[1], "stroke");
  EXPECT_NE(c0, c1);
  EXPECT_NE(lg.find("fill=\"" + c0 + "\""), std::string::npos);
  EXPECT_NE(lg.find("fill=\"" + c1 + "\""), std::string::npos);
}

TEST(ReportSvg, YAxisIsFlipped) {
  const std::string svg = fleet::render_svg(small_scenario(), small_record(), {});
  const auto traj = tags_with_class(svg, "polyline", "trajectory");
  ASSERT_EQ(traj.size(), 2u);
  const std::vector<Vec2> a = polyline_points(traj[0]);  // world y rises 0 -> 3
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t i = 1; i < a.size(); ++i) {
    EXPECT_LT(a[i].y(), a[i - 1].y()) << i;  // higher world y, smaller SVG y
    EXPECT_GT(a[i].x(), a[i - 1].x()) << i;  // x is not flipped
  }
  // Scale is pixels_per_metre: 1 m of world y is 60 px.
  EXPECT_NEAR(a[0].y() - a[1].y(), 60.0, 1e-9);
  const std::vector<Vec2> b = polyline_points(traj[1]);  // world y falls
  ASSERT_EQ(b.size(), 4u);
  EXPECT_GT(b.back().y(), b.front().y());

  // The bounds rectangle: its top edge is world max y.
  const auto bounds = tags_with_class(svg, "rect", "bounds");
  ASSERT_EQ(bounds.size(), 1u);
  const double top = num_attr(bounds[0], "y");
  EXPECT_NEAR(a[0].y() - top, (4.0 - 0.0) * 60.0, 1e-9);
  EXPECT_NEAR(num_attr(bounds[0], "width"), 6.0 * 60.0, 1e-9);
  EXPECT_NEAR(num_attr(bounds[0], "height"), 5.0 * 60.0, 1e-9);
  // The viewBox contains the bounds with a margin.
  std::istringstream vb(attr_of(svg.substr(svg.find("<svg")), "viewBox"));
  double vx = 0, vy = 0, vw = 0, vh = 0;
  vb >> vx >> vy >> vw >> vh;
  EXPECT_LT(vx, num_attr(bounds[0], "x"));
  EXPECT_LT(vy, top);
  EXPECT_GT(vw, num_attr(bounds[0], "x") + 6.0 * 60.0);
  EXPECT_GT(vh, top + 5.0 * 60.0);

  // Start and final circles sit on the first and last trajectory points; radius scaled.
  const auto starts = tags_with_class(svg, "circle", "start");
  const auto finals = tags_with_class(svg, "circle", "final");
  EXPECT_NEAR(num_attr(starts[0], "cx"), a.front().x(), 1e-9);
  EXPECT_NEAR(num_attr(starts[0], "cy"), a.front().y(), 1e-9);
  EXPECT_NEAR(num_attr(finals[0], "cx"), a.back().x(), 1e-9);
  EXPECT_NEAR(num_attr(finals[0], "cy"), a.back().y(), 1e-9);
  EXPECT_NEAR(num_attr(starts[0], "r"), 0.2 * 60.0, 1e-9);
  EXPECT_NEAR(num_attr(finals[1], "r"), 0.25 * 60.0, 1e-9);
}

TEST(ReportSvg, DownsamplesLongTracks) {
  RunRecord r = small_record();
  r.agents.resize(1);
  AgentTrack& a = r.agents[0];
  const int ticks = 5000;
  r.ticks = ticks;
  a.position.clear();
  for (int k = 0; k <= ticks; ++k) {
    const double t = k * 0.001;
    a.position.emplace_back(4.0 * t / 5.0, 3.0 * std::sin(t));
  }
  a.position.back() = Vec2(4.25, 2.75);  // distinctive last point
  std::vector<Vec2> nominal;
  for (int k = 0; k <= ticks; ++k) nominal.emplace_back(k * 0.0008, 1.0);
  const std::string svg = fleet::render_svg(small_scenario(), r, {nominal});
  const auto traj = tags_with_class(svg, "polyline", "trajectory");
  ASSERT_EQ(traj.size(), 1u);
  const std::vector<Vec2> pts = polyline_points(traj[0]);
  EXPECT_LE(pts.size(), 400u);
  EXPECT_GE(pts.size(), 100u);
  const auto starts = tags_with_class(svg, "circle", "start");
  const auto finals = tags_with_class(svg, "circle", "final");
  ASSERT_EQ(starts.size(), 1u);
  ASSERT_EQ(finals.size(), 1u);
  EXPECT_NEAR(pts.front().x(), num_attr(starts[0], "cx"), 1e-9);
  EXPECT_NEAR(pts.front().y(), num_attr(starts[0], "cy"), 1e-9);
  EXPECT_NEAR(pts.back().x(), num_attr(finals[0], "cx"), 1e-9);
  EXPECT_NEAR(pts.back().y(), num_attr(finals[0], "cy"), 1e-9);
  EXPECT_NEAR(pts.back().x() - pts.front().x(), 4.25 * 60.0, 1e-9);
  // The nominal path is capped too.
  const auto nom = tags_with_class(svg, "path", "nominal");
  ASSERT_EQ(nom.size(), 1u);
  EXPECT_LE(count_of(attr_of(nom[0], "d"), " L "), 399u);
  EXPECT_LT(svg.size(), 60000u);
}

TEST(ReportSvg, NominalPathsDashedAndOptional) {
  const std::vector<std::vector<Vec2>> paths = {{Vec2(0, 0), Vec2(1, 2.5), Vec2(1.5, 3)}};
  fleet::SvgOptions opt;
  std::string svg = fleet::render_svg(small_scenario(), small_record(), paths, opt);
  const auto nom = tags_with_class(svg, "path", "nominal");
  ASSERT_EQ(nom.size(), 1u);  // only agent 0 has one
  EXPECT_FALSE(attr_of(nom[0], "stroke-dasharray").empty());
  EXPECT_EQ(count_of(attr_of(nom[0], "d"), " L "), 2u);
  opt.show_nominal = false;
  svg = fleet::render_svg(small_scenario(), small_record(), paths, opt);
  EXPECT_TRUE(tags_with_class(svg, "path", "nominal").empty());
}

TEST(ReportSvg, DeterministicAndFixedDecimals) {
  const Scenario s = small_scenario();
  const RunRecord r = small_record();
  const std::vector<std::vector<Vec2>> paths = {{Vec2(0, 0), Vec2(1.5, 3)}};
  const std::string a = fleet::render_svg(s, r, paths);
  const Scenario s2 = s;
  const RunRecord r2 = r;
  const std::string b = fleet::render_svg(s2, r2, paths);
  EXPECT_EQ(a, b);
  // Every number in the points of a polyline has exactly three decimals.
  const auto traj = tags_with_class(a, "polyline", "trajectory");
  ASSERT_FALSE(traj.empty());
  const std::string pts = attr_of(traj[0], "points");
  std::size_t dots = 0;
  for (std::size_t p = pts.find('.'); p != std::string::npos; p = pts.find('.', p + 1)) {
    ++dots;
    ASSERT_LE(p + 3, pts.size());
    for (int k = 1; k <= 3; ++k) EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(pts[p + k])));
    EXPECT_TRUE(p + 4 == pts.size() || pts[p + 4] == ',' || pts[p + 4] == ' ');
  }
  EXPECT_EQ(dots, 8u);
  // Different input, different picture.
  RunRecord r3 = r;
  r3.agents[0].position[2].y() += 0.01;
  EXPECT_NE(fleet::render_svg(s, r3, paths), a);
}

TEST(ReportSvg, WritesFileAndReportsFailure) {
  const Scenario s = small_scenario();
  const RunRecord r = small_record();
  const std::string path = temp_path("picture.svg");
  std::string error;
  ASSERT_TRUE(fleet::write_svg_file(s, r, {}, path, &error)) << error;
  EXPECT_EQ(read_all(path), fleet::render_svg(s, r, {}));
  fleet::SvgOptions opt;
  opt.pixels_per_metre = 30.0;
  ASSERT_TRUE(fleet::write_svg_file(s, r, {}, opt, path, &error)) << error;
  EXPECT_EQ(read_all(path), fleet::render_svg(s, r, {}, opt));
  std::remove(path.c_str());
  EXPECT_FALSE(fleet::write_svg_file(s, r, {}, "/nonexistent-dir-xyz/p.svg", &error));
  EXPECT_FALSE(error.empty());
}

// Recordings over DDS can be incomplete: tracks of different lengths, shorter
// than ticks + 1, velocities shorter than positions, an agent with no sample.
// The writers must neither read past a track nor drop a row.
RunRecord incomplete_record() {
  RunRecord r = small_record();
  r.agents[0].position.resize(2);
  r.agents[0].velocity.resize(1);
  r.agents[0].control.resize(1);
  r.agents[0].mode.clear();
  r.agents[1].position.clear();
  r.agents[1].velocity.clear();
  return r;
}

TEST(ReportCsv, IncompleteTracksGiveEmptyCellsNotFewerRows) {
  const RunRecord r = incomplete_record();
  const std::vector<std::string> lines = lines_of(csv_of(r));
  ASSERT_EQ(lines.size(), static_cast<std::size_t>((r.ticks + 1) * 2 + 1));
  for (std::size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(csv_fields(lines[i]).size(), 11u) << lines[i];
  EXPECT_EQ(lines[1], "0,a1,0,0,0,0,8,16,8,16,");           // mode lacks tick 0
  EXPECT_EQ(lines[3], "0.25,a1,0.5,1,,,,,1,0.125,");       // no velocity, control at tick 1
  EXPECT_EQ(lines[5], "0.5,a1,,,,,,,-8,-16,");             // past the end of its positions
  EXPECT_EQ(lines[2], "0,\"a<&\"\"b\",,,,,-4,-8,-4,-8,navigating");  // b: no state, its control
}

TEST(ReportSvg, IncompleteTracksStillDrawWellFormed) {
  const std::string svg = fleet::render_svg(small_scenario(), incomplete_record(), {});
  std::string why;
  EXPECT_TRUE(well_formed_xml(svg, &why)) << why;
  EXPECT_EQ(tags_with_class(svg, "polyline", "trajectory").size(), 1u);  // b has no samples
  EXPECT_EQ(tags_with_class(svg, "circle", "final").size(), 1u);
  EXPECT_EQ(tags_with_class(svg, "path", "goal").size(), 2u);            // both goals are known
}
