#include "apps/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <string_view>
#include <system_error>
#include <utility>

#include "common/error.h"
#include "common/files.h"
#include "common/rng.h"
#include "crowds/agent.h"
#include "crowds/crowd.h"
#include "crowds/kinds.h"

// How it works: the text is loaded into a yaml-cpp node tree; every map is read through
// MapFields, which rejects unknown and duplicate keys up front, and every value through the
// To*() readers, which check the type and the range and know the value's key path and position.
// Everything derived from `seed` (sensor noise seed, clothing, spawned agents) is computed by
// Finish() once the whole file has been read, so the seed's place in the file does not matter.
// The ranges below are documented in docs/scenario.md: change both together.

namespace crowdbench::apps {
namespace {

/// Perception methods a scenario may name. Add the name here when a method is added.
constexpr std::array<std::string_view, 3> kMethodNames{"euclidean_clusters", "crowd_flow", "hog"};
constexpr std::array<std::pair<std::string_view, perception::crowd_flow::FlowAlgorithm>, 2>
    kFlowAlgorithms{{{"dis", perception::crowd_flow::FlowAlgorithm::kDis},
                     {"farneback", perception::crowd_flow::FlowAlgorithm::kFarneback}}};

/// Euclidean-cluster neighbour searches by their names in the file.
constexpr std::array<std::pair<std::string_view, perception::euclidean_clusters::ClusterSearch>, 2>
    kClusterSearches{{
        {"grid", perception::euclidean_clusters::ClusterSearch::kGrid},
        {"kdtree", perception::euclidean_clusters::ClusterSearch::kKdTree},
    }};

/// Sensor depth models by their names in the file.
constexpr std::array<std::pair<std::string_view, render::DepthModel>, 3> kDepthModels{{
    {"kinect_v1", render::DepthModel::kKinectV1},
    {"kinect_v2", render::DepthModel::kKinectV2},
    {"ideal", render::DepthModel::kIdeal},
}};

// ---------------------------------------------------------------------------------------------
// Formatting.

std::string Num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string XY(const Eigen::Vector2d& v) { return "[" + Num(v.x()) + ", " + Num(v.y()) + "]"; }

template <typename Names>
std::string Join(const Names& names) {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  return s;
}

/// A closed, half-open or open interval of doubles, printed as "[0, 3]", "(0, 3600]", ….
struct Range {
  double lo, hi;
  bool lo_open = false;
  bool hi_open = false;
  bool Contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string Str() const {
    return std::string(lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) + (hi_open ? ")" : "]");
  }
};
constexpr Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr Range OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
constexpr Range Open(double lo, double hi) { return {lo, hi, true, true}; }

struct IntRange {
  int64_t lo, hi;
  std::string Str() const { return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]"; }
};

// The ranges of the schema (docs/scenario.md lists the same).
constexpr Range kCoordinate = Closed(-1000, 1000);  ///< Any floor coordinate (m).
constexpr int64_t kMaxId = 1000000000;
constexpr double kMinHallSize_m = 0.5;
/// spawner.min_leg_m ≤ this × region diagonal: from the region's centre no point is farther
/// than half the diagonal, so a larger leg could never be drawn from there.
constexpr double kMinLegFraction = 0.5;
constexpr double kSamePoint_m = 1e-6;     ///< Consecutive path points closer than this repeat.

// ---------------------------------------------------------------------------------------------
// Scalars.

bool IsQuoted(const YAML::Node& n) {
  // yaml-cpp tags plain scalars "?" and quoted ones "!"; an explicit !!str is a string too.
  return n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str";
}

/// Strips one leading '+' (YAML allows it, std::from_chars does not).
std::string_view NumberText(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  return s;
}

std::optional<double> ParseDouble(std::string_view s) {
  // YAML's spellings of infinity and NaN (out of every range, but then said so).
  for (std::string_view inf : {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"}) {
    if (s == inf) return std::numeric_limits<double>::infinity();
  }
  for (std::string_view inf : {"-.inf", "-.Inf", "-.INF"}) {
    if (s == inf) return -std::numeric_limits<double>::infinity();
  }
  for (std::string_view nan : {".nan", ".NaN", ".NAN"}) {
    if (s == nan) return std::numeric_limits<double>::quiet_NaN();
  }
  s = NumberText(s);
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

/// Words for what a node holds, for "expected X, got Y".
std::string Describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      break;
  }
  std::string text = n.Scalar();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  if (IsQuoted(n)) return "the quoted string \"" + text + "\"";
  if (ParseDouble(text)) return text;
  return "\"" + text + "\"";
}

// ---------------------------------------------------------------------------------------------
// Values with their place in the file.

/// A node of the document, the key path that names it ("agents[2].speed_mps") and where it is.
class Field {
 public:
  Field(const std::string* source, YAML::Node node, std::string path, YAML::Mark mark)
      : source_(source), node_(std::move(node)), path_(std::move(path)), mark_(mark) {}

  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const YAML::Mark& mark() const { return mark_; }
  const std::string* source() const { return source_; }
  int line() const { return mark_.line + 1; }

  /// Throws "SOURCE:LINE:COL: PATH: message".
  [[noreturn]] void Fail(const std::string& message) const {
    std::string where = *source_;
    if (!mark_.is_null()) {
      where += ":" + std::to_string(mark_.line + 1) + ":" + std::to_string(mark_.column + 1);
    }
    CB_FAIL(OneLine(where + ": " + (path_.empty() ? "" : path_ + ": ") + message));
  }

  /// The element i of a list (its mark, or the list's where it has none).
  Field Element(size_t i, const YAML::Node& element) const {
    // An empty element's mark points past it (often at the next line): use the list's.
    const YAML::Mark m = element.IsNull() || element.Mark().is_null() ? mark_ : element.Mark();
    return Field(source_, element, path_ + "[" + std::to_string(i) + "]", m);
  }

 private:
  const std::string* source_;
  YAML::Node node_;
  std::string path_;
  YAML::Mark mark_;
};

/// The keys of a map, checked against the allowed ones. A null value (`scene:` with nothing
/// under it) counts as an empty map.
class MapFields {
 public:
  MapFields(const Field& self, std::initializer_list<std::string_view> allowed) : self_(self) {
    const YAML::Node& node = self.node();
    if (node.IsNull()) return;
    if (!node.IsMap()) {
      self.Fail("expected a map (keys: " + Join(allowed) + "), got " + Describe(node));
    }
    const std::string prefix = self.path().empty() ? "" : self.path() + ".";
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;  // copies: `it->` yields a temporary
      const YAML::Mark key_mark = key.Mark().is_null() ? self.mark() : key.Mark();
      if (!key.IsScalar()) {
        Field(self.source(), key, self.path(), key_mark)
            .Fail("a key must be a name, got " + Describe(key));
      }
      const std::string name = key.Scalar();
      const Field key_field(self.source(), key, prefix + name, key_mark);
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        key_field.Fail("unknown key (allowed: " + Join(allowed) + ")");
      }
      for (const auto& [other, field, other_key_mark] : entries_) {
        if (other == name) {
          key_field.Fail("duplicate key (first given at line " +
                         std::to_string(other_key_mark.line + 1) + ")");
        }
      }
      const YAML::Node value = it->second;
      // A missing value's mark points past the key (often at the next line): use the key's.
      const YAML::Mark value_mark =
          value.IsNull() || value.Mark().is_null() ? key_mark : value.Mark();
      entries_.push_back({name, Field(self.source(), value, prefix + name, value_mark), key_mark});
    }
  }

  const Field& self() const { return self_; }

  std::optional<Field> Get(std::string_view key) const {
    for (const auto& e : entries_) {
      if (e.name == key) return e.field;
    }
    return std::nullopt;
  }
  bool Has(std::string_view key) const { return Get(key).has_value(); }

  /// Where to report a problem with `key`: its value when given, else the map (and the key's
  /// path either way, since the problem is with the key's value, given or default).
  Field At(std::string_view key) const {
    if (auto f = Get(key)) return *f;
    return Field(self_.source(), self_.node(),
                 (self_.path().empty() ? "" : self_.path() + ".") + std::string(key),
                 self_.mark());
  }

 private:
  struct Entry {
    std::string name;
    Field field;
    YAML::Mark key_mark;
  };
  Field self_;
  std::vector<Entry> entries_;
};

/// A scalar that is not quoted, else "expected WHAT, got …".
const std::string& PlainScalar(const Field& f, const std::string& what) {
  if (!f.node().IsScalar() || IsQuoted(f.node())) {
    f.Fail("expected " + what + ", got " + Describe(f.node()));
  }
  return f.node().Scalar();
}

double ToDouble(const Field& f, const Range& range) {
  const std::string& text = PlainScalar(f, "a number");
  const std::optional<double> v = ParseDouble(text);
  if (!v) f.Fail("expected a number, got " + Describe(f.node()));
  if (!range.Contains(*v)) f.Fail(text + " is out of range " + range.Str());
  return *v;
}

int64_t ToInt(const Field& f, const IntRange& range) {
  const std::string& text = PlainScalar(f, "an integer");
  const std::string_view s = NumberText(text);
  int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  const bool whole = !s.empty() && r.ptr == s.data() + s.size();
  if (whole && r.ec == std::errc::result_out_of_range) {
    f.Fail(text + " is out of range " + range.Str());
  }
  if (!whole || r.ec != std::errc()) f.Fail("expected an integer, got " + Describe(f.node()));
  if (v < range.lo || v > range.hi) f.Fail(text + " is out of range " + range.Str());
  return v;
}

uint64_t ToUint64(const Field& f) {
  const std::string& text = PlainScalar(f, "a non-negative integer");
  const std::string_view s = NumberText(text);
  const std::string range = "[0, " + std::to_string(std::numeric_limits<uint64_t>::max()) + "]";
  uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  const bool whole = !s.empty() && r.ptr == s.data() + s.size();
  if (whole && r.ec == std::errc()) return v;
  if (whole && r.ec == std::errc::result_out_of_range) f.Fail(text + " is out of range " + range);
  int64_t negative = 0;
  const auto rn = std::from_chars(s.data(), s.data() + s.size(), negative);
  if (!s.empty() && rn.ptr == s.data() + s.size() &&
      (rn.ec == std::errc() || rn.ec == std::errc::result_out_of_range)) {
    f.Fail(text + " is out of range " + range);
  }
  f.Fail("expected a non-negative integer, got " + Describe(f.node()));
}

int ToIntValue(const Field& f, const IntRange& range) { return static_cast<int>(ToInt(f, range)); }

bool ToBool(const Field& f) {
  const std::string& text = PlainScalar(f, "a boolean (true or false)");
  if (text == "true") return true;
  if (text == "false") return false;
  f.Fail("expected a boolean (true or false), got " + Describe(f.node()));
}

std::string ToString(const Field& f) {
  if (!f.node().IsScalar()) f.Fail("expected a string, got " + Describe(f.node()));
  return f.node().Scalar();
}

/// One of `names`, else "unknown value X (allowed: …)".
template <typename T>
T ToChoice(const Field& f, std::optional<T> (*from_name)(std::string_view),
           const std::string& allowed) {
  const std::string text = ToString(f);
  const std::optional<T> v = from_name(text);
  if (!v) f.Fail("unknown value \"" + text + "\" (allowed: " + allowed + ")");
  return *v;
}

/// The elements of a list; a null value counts as an empty list.
std::vector<Field> ToList(const Field& f, const std::string& of_what) {
  std::vector<Field> out;
  if (f.node().IsNull()) return out;
  if (!f.node().IsSequence()) {
    f.Fail("expected a list of " + of_what + ", got " + Describe(f.node()));
  }
  size_t i = 0;
  for (auto it = f.node().begin(); it != f.node().end(); ++it, ++i) {
    out.push_back(f.Element(i, *it));
  }
  return out;
}

/// A list of exactly `n` numbers in `range`.
std::vector<double> ToNumbers(const Field& f, size_t n, const std::string& shape,
                              const Range& range) {
  const std::string expected = "expected " + shape + " (a list of " + std::to_string(n) +
                               " numbers), got ";
  if (!f.node().IsSequence()) f.Fail(expected + Describe(f.node()));
  if (f.node().size() != n) {
    f.Fail(expected + "a list of " + std::to_string(f.node().size()) + " items");
  }
  std::vector<double> out;
  size_t i = 0;
  for (auto it = f.node().begin(); it != f.node().end(); ++it, ++i) {
    out.push_back(ToDouble(f.Element(i, *it), range));
  }
  return out;
}

Eigen::Vector2d ToXY(const Field& f, const Range& range = kCoordinate) {
  const std::vector<double> v = ToNumbers(f, 2, "[x, y]", range);
  return {v[0], v[1]};
}

Eigen::Vector3f ToRgb(const Field& f) {
  const std::vector<double> v = ToNumbers(f, 3, "[r, g, b]", Closed(0, 1));
  return Eigen::Vector3d(v[0], v[1], v[2]).cast<float>();
}

// Optional keys: leave *out alone (the struct default) when the key is absent.
void Read(const MapFields& m, std::string_view key, double* out, const Range& range) {
  if (auto f = m.Get(key)) *out = ToDouble(*f, range);
}
void Read(const MapFields& m, std::string_view key, int* out, const IntRange& range) {
  if (auto f = m.Get(key)) *out = ToIntValue(*f, range);
}
void Read(const MapFields& m, std::string_view key, bool* out) {
  if (auto f = m.Get(key)) *out = ToBool(*f);
}
void Read(const MapFields& m, std::string_view key, Eigen::Vector2d* out) {
  if (auto f = m.Get(key)) *out = ToXY(*f);
}

/// `lo_key` < `hi_key`, reported at whichever of the two the file gives (the upper one if both).
void CheckLess(const MapFields& m, std::string_view lo_key, double lo, std::string_view hi_key,
               double hi) {
  if (lo < hi) return;
  if (m.Has(hi_key) || !m.Has(lo_key)) {
    m.At(hi_key).Fail(Num(hi) + " must be greater than " + std::string(lo_key) + " (" + Num(lo) +
                      ")");
  }
  m.At(lo_key).Fail(Num(lo) + " must be less than " + std::string(hi_key) + " (" + Num(hi) + ")");
}

// ---------------------------------------------------------------------------------------------
// Sections.

void ParseScene(const Field& f, scenes::HallConfig* hall) {
  const MapFields scene(f, {"hall", "pillars"});
  if (auto hf = scene.Get("hall")) {
    const MapFields m(*hf, {"min_m", "max_m", "wall_height_m", "wall_thickness_m", "shadows"});
    Read(m, "min_m", &hall->min_m);
    Read(m, "max_m", &hall->max_m);
    Read(m, "wall_height_m", &hall->wall_height_m, Closed(0.5, 20));
    Read(m, "wall_thickness_m", &hall->wall_thickness_m, Closed(0.01, 2));
    Read(m, "shadows", &hall->shadows);
    const Eigen::Vector2d size = hall->max_m - hall->min_m;
    if (!(size.x() >= kMinHallSize_m && size.y() >= kMinHallSize_m)) {
      (m.Has("max_m") || !m.Has("min_m") ? m.At("max_m") : m.At("min_m"))
          .Fail("max_m must exceed min_m by at least " + Num(kMinHallSize_m) +
                " m in x and y (min_m " + XY(hall->min_m) + ", max_m " + XY(hall->max_m) + ")");
    }
  }
  if (auto pf = scene.Get("pillars")) {
    hall->pillars.clear();
    for (const Field& el : ToList(*pf, "pillars {center_m, radius_m}")) {
      const MapFields m(el, {"center_m", "radius_m"});
      scenes::Pillar p;
      Read(m, "center_m", &p.center_m);
      Read(m, "radius_m", &p.radius_m, OpenClosed(0, 5));
      const bool inside = (p.center_m.array() > hall->min_m.array()).all() &&
                          (p.center_m.array() < hall->max_m.array()).all();
      if (!inside) {
        m.At("center_m").Fail("centre " + XY(p.center_m) + " lies outside the hall (min_m " +
                              XY(hall->min_m) + ", max_m " + XY(hall->max_m) + ")");
      }
      hall->pillars.push_back(p);
    }
  }
}

/// The value of a named choice (an enum spelled as a string in the file).
template <typename T, size_t N>
T ToChoice(const Field& f, const std::array<std::pair<std::string_view, T>, N>& choices) {
  const std::string name = ToString(f);
  std::vector<std::string_view> names;
  for (const auto& [n, value] : choices) {
    if (n == name) return value;
    names.push_back(n);
  }
  f.Fail("unknown value \"" + name + "\" (allowed: " + Join(names) + ")");
}

/// The sensor stands inside the hall, below the top of its walls (`where`: the sensor map, or
/// the document when it has none).
void CheckSensorInHall(const Field& where, const sim::CameraMount& cam,
                       const scenes::HallConfig& hall) {
  const bool given = where.node().IsMap();
  auto fail_at = [&](const char* key, const std::string& message) {
    if (given && where.node()[key]) {
      const YAML::Node v = where.node()[key];
      Field(where.source(), v, where.path() + "." + key, v.Mark()).Fail(message);
    }
    where.Fail(std::string("sensor.") + key + " (the default) " + message);
  };
  if (!((cam.position_m.array() > hall.min_m.array()).all() &&
        (cam.position_m.array() < hall.max_m.array()).all()))
    fail_at("position_m", XY(cam.position_m) + " lies outside the hall " + XY(hall.min_m) +
                              " to " + XY(hall.max_m));
  if (cam.height_m >= hall.wall_height_m)
    fail_at("height_m", Num(cam.height_m) + " is not below the hall's wall_height_m " +
                            Num(hall.wall_height_m));
}

void ParseRange(const MapFields& parent, render::RangeLimits* r) {
  auto f = parent.Get("range");
  if (!f) return;
  const MapFields m(*f, {"enabled", "min_m", "max_m"});
  Read(m, "enabled", &r->enabled);
  Read(m, "min_m", &r->min_m, Closed(0, 10));
  Read(m, "max_m", &r->max_m, OpenClosed(0, 20));
  CheckLess(m, "min_m", r->min_m, "max_m", r->max_m);
}

void ParseEffects(const MapFields& parent, render::EdgeConfig* edge, render::GrazingConfig* grazing,
                  render::DarkMaterialConfig* dark, render::DropoutConfig* dropout) {
  if (auto f = parent.Get("edge")) {
    const MapFields m(*f, {"enabled", "radius_px", "jump_ratio"});
    Read(m, "enabled", &edge->enabled);
    Read(m, "radius_px", &edge->radius_px, IntRange{1, 5});
    Read(m, "jump_ratio", &edge->jump_ratio, OpenClosed(0, 1));
  }
  if (auto f = parent.Get("grazing")) {
    const MapFields m(*f, {"enabled", "limit_deg"});
    Read(m, "enabled", &grazing->enabled);
    Read(m, "limit_deg", &grazing->limit_deg, Open(0, 90));
  }
  if (auto f = parent.Get("dark_material")) {
    const MapFields m(*f, {"enabled", "min_return"});
    Read(m, "enabled", &dark->enabled);
    Read(m, "min_return", &dark->min_return, Closed(0, 1));
  }
  if (auto f = parent.Get("dropout")) {
    const MapFields m(*f, {"enabled", "probability"});
    Read(m, "enabled", &dropout->enabled);
    Read(m, "probability", &dropout->probability, Closed(0, 1));
  }
}

std::array<double, 3> ToRgbSigmas(const Field& f) {
  const std::vector<double> v = ToNumbers(f, 3, "[r, g, b]", Closed(0, 0.5));
  return {v[0], v[1], v[2]};
}

void ParseSensor(const Field& f, sim::CameraMount* cam, render::DepthSensorConfig* sensor,
                 std::optional<uint64_t>* sensor_seed) {
  const MapFields m(f, {"model", "position_m", "height_m", "yaw_deg", "pitch_deg", "fovy_deg",
                        "f_px", "width_px", "height_px", "seed", "kinect_v1", "kinect_v2",
                        "color"});
  if (auto mf = m.Get("model")) sensor->model = ToChoice(*mf, kDepthModels);
  if (sensor->model == render::DepthModel::kKinectV2) {
    // The ToF camera: 512 × 424 px, fx = fy ≈ 365.5 px (≈ 70.6° × 60°).
    cam->width_px = 512;
    cam->height_px = 424;
    cam->fovy_deg = 2.0 * std::atan(212.0 / 365.5) * 180.0 / M_PI;
  }
  Read(m, "position_m", &cam->position_m);
  Read(m, "height_m", &cam->height_m, OpenClosed(0.05, 5));
  Read(m, "yaw_deg", &cam->yaw_deg, Closed(-360, 360));
  Read(m, "pitch_deg", &cam->pitch_deg, Closed(-89, 89));
  Read(m, "width_px", &cam->width_px, IntRange{16, 4096});
  Read(m, "height_px", &cam->height_px, IntRange{16, 4096});
  if (m.Has("fovy_deg") && m.Has("f_px")) m.At("f_px").Fail("give fovy_deg or f_px, not both");
  Read(m, "fovy_deg", &cam->fovy_deg, Closed(10, 120));
  if (auto ff = m.Get("f_px")) {
    // Square pixels, principal point at the centre: MuJoCo 2.2.2's camera has only fovy.
    const double f_px = ToDouble(*ff, Open(1, 20000));
    cam->fovy_deg = 2.0 * std::atan(0.5 * cam->height_px / f_px) * 180.0 / M_PI;
    if (cam->fovy_deg < 10 || cam->fovy_deg > 120)
      ff->Fail("gives a vertical field of view of " + Num(cam->fovy_deg) + " deg, outside [10, 120]");
  }
  if (auto sf = m.Get("seed")) *sensor_seed = static_cast<uint64_t>(ToIntValue(*sf, IntRange{0, 2147483647}));
  if (auto kf = m.Get("kinect_v1")) {
    const MapFields k(*kf, {"range", "baseline_m", "disparity_step_px", "axial_noise",
                            "noise_includes_quantisation", "lateral_noise", "quantisation",
                            "projector_shadow", "edge", "grazing", "dark_material", "dropout"});
    render::KinectV1Config& c = sensor->kinect_v1;
    ParseRange(k, &c.range);
    Read(k, "baseline_m", &c.baseline_m, OpenClosed(0, 1));
    Read(k, "disparity_step_px", &c.disparity_step_px, OpenClosed(0, 4));
    Read(k, "axial_noise", &c.axial_noise);
    Read(k, "noise_includes_quantisation", &c.noise_includes_quantisation);
    Read(k, "lateral_noise", &c.lateral_noise);
    Read(k, "quantisation", &c.quantisation);
    Read(k, "projector_shadow", &c.projector_shadow);
    ParseEffects(k, &c.edge, &c.grazing, &c.dark_material, &c.dropout);
  }
  if (auto kf = m.Get("kinect_v2")) {
    const MapFields k(*kf, {"range", "axial_noise", "flying_pixels", "filtered_share", "edge",
                            "output_step_m", "grazing", "dark_material", "dropout"});
    render::KinectV2Config& c = sensor->kinect_v2;
    ParseRange(k, &c.range);
    Read(k, "axial_noise", &c.axial_noise);
    Read(k, "flying_pixels", &c.flying_pixels);
    Read(k, "filtered_share", &c.filtered_share, Closed(0, 1));
    Read(k, "output_step_m", &c.output_step_m, Closed(0, 0.1));
    ParseEffects(k, &c.edge, &c.grazing, &c.dark_material, &c.dropout);
  }
  if (auto cf = m.Get("color")) {
    const MapFields k(*cf, {"noise", "shot_rgb", "read_rgb", "motion_blur", "exposure_s",
                            "blur_taps"});
    render::ColorNoiseConfig& c = sensor->color;
    Read(k, "noise", &c.enabled);
    if (auto v = k.Get("shot_rgb")) c.shot_rgb = ToRgbSigmas(*v);
    if (auto v = k.Get("read_rgb")) c.read_rgb = ToRgbSigmas(*v);
    Read(k, "motion_blur", &c.motion_blur);
    Read(k, "exposure_s", &c.exposure_s, Closed(0, 0.2));
    Read(k, "blur_taps", &c.blur_taps, IntRange{2, 32});
  }
}

/// What an explicit agent still needs once the seed is known.
struct PendingAgent {
  Field where;  ///< The id when given, else the agent's map (path "agents[i].id" either way).
  bool id_given = false;
  std::optional<Eigen::Vector3f> shirt, trousers, skin, hair;
  std::optional<int> pattern;
};

/// Clothing patterns by their names in the file (crowds::Appearance::pattern).
constexpr std::array<std::pair<std::string_view, int>, 3> kPatterns{{
    {"plain", 0}, {"checks", 1}, {"speckle", 2}}};

void ParseAgents(const Field& f, std::vector<crowds::AgentSpec>* agents,
                 std::vector<PendingAgent>* pending) {
  std::map<int, size_t> index_of_id;
  const std::vector<Field> list = ToList(f, "agents");
  for (size_t i = 0; i < list.size(); ++i) {
    const MapFields m(list[i], {"id", "kind", "motion", "path_m", "speed_mps", "start_time_s",
                                "end", "height_m", "second_height_m", "appearance"});
    crowds::AgentSpec a;
    PendingAgent p{m.At("id"), m.Has("id"), {}, {}, {}, {}, {}};
    a.id = static_cast<int>(i + 1);
    Read(m, "id", &a.id, IntRange{0, kMaxId});
    if (auto kf = m.Get("kind")) {
      a.kind = ToChoice<crowds::AgentKind>(*kf, &crowds::KindFromName, crowds::AllKindNames());
    }
    if (auto mf = m.Get("motion")) {
      a.motion = ToChoice<crowds::Motion>(*mf, &crowds::MotionFromName, "scripted, social_force");
    }
    // Stature defaults to the kind's mean (a child is not 1.75 m tall).
    a.height_m = crowds::Profile(a.kind).height_mean_m;
    const std::optional<Field> path = m.Get("path_m");
    if (!path) list[i].Fail("path_m is required (a list of [x, y] points, one to stand still)");
    const std::vector<Field> points = ToList(*path, "[x, y] points");
    if (points.empty()) path->Fail("needs at least one [x, y] point");
    for (size_t j = 0; j < points.size(); ++j) {
      const Eigen::Vector2d q = ToXY(points[j]);
      if (j > 0 && (q - a.path_m.back()).norm() <= kSamePoint_m) {
        points[j].Fail(XY(q) + " repeats the point before it (consecutive points must differ)");
      }
      a.path_m.push_back(q);
    }
    Read(m, "speed_mps", &a.speed_mps, Closed(0, 3));
    Read(m, "start_time_s", &a.start_time_s, Closed(0, 3600));
    if (auto ef = m.Get("end")) {
      a.end = ToChoice<crowds::PathEnd>(*ef, &crowds::PathEndFromName,
                                        "stop, loop, bounce, leave");
      if (a.end == crowds::PathEnd::kLeave && a.motion != crowds::Motion::kSocialForce)
        ef->Fail("leave needs motion: social_force (a scripted agent cannot leave the scene)");
      if (a.end == crowds::PathEnd::kLoop && a.path_m.size() > 1 &&
          (a.path_m.back() - a.path_m.front()).norm() <= kSamePoint_m) {
        points.back().Fail(XY(a.path_m.back()) + " is the first point again: a loop closes "
                           "itself, leave the last point out");
      }
    }
    Read(m, "height_m", &a.height_m, Closed(0.8, 2.3));
    Read(m, "second_height_m", &a.second_height_m, Closed(0.8, 2.3));
    if (m.Has("second_height_m") && a.kind != crowds::AgentKind::kPushWheelchair)
      m.At("second_height_m").Fail("applies to kind push_wheelchair only (the seated person)");
    if (auto af = m.Get("appearance")) {
      const MapFields ap(*af, {"shirt_rgb", "trousers_rgb", "skin_rgb", "hair_rgb", "pattern"});
      if (auto c = ap.Get("shirt_rgb")) p.shirt = ToRgb(*c);
      if (auto c = ap.Get("trousers_rgb")) p.trousers = ToRgb(*c);
      if (auto c = ap.Get("skin_rgb")) p.skin = ToRgb(*c);
      if (auto c = ap.Get("hair_rgb")) p.hair = ToRgb(*c);
      if (auto c = ap.Get("pattern")) p.pattern = ToChoice(*c, kPatterns);
    }
    const auto [it, fresh] = index_of_id.emplace(a.id, i);
    if (!fresh) {
      const PendingAgent& first = (*pending)[it->second];
      const std::string first_desc = "agents[" + std::to_string(it->second) + "] (line " +
                                     std::to_string(first.where.line()) + ")";
      if (p.id_given) {
        p.where.Fail(std::to_string(a.id) + " is already the id of " + first_desc +
                     "; ids must be unique");
      }
      p.where.Fail(std::to_string(a.id) + " (list index + 1, as id is not given) is already " +
                   "the id of " + first_desc + "; ids must be unique");
    }
    agents->push_back(std::move(a));
    pending->push_back(std::move(p));
  }
}

/// A map of kind name → weight ≥ 0 with a positive total; `standing` only where allowed.
std::array<double, crowds::kAgentKindCount> ToKindWeights(const Field& kf, bool allow_standing) {
  std::array<double, crowds::kAgentKindCount> weights{};
  std::string allowed;
  for (int k = 0; k < crowds::kAgentKindCount; ++k) {
    const auto kind = static_cast<crowds::AgentKind>(k);
    if (kind == crowds::AgentKind::kStanding && !allow_standing) continue;
    allowed += (allowed.empty() ? "" : ", ") + std::string(crowds::KindName(kind));
  }
  if (!kf.node().IsMap())
    kf.Fail("expected a map of kind: weight (" + allowed + "), got " + Describe(kf.node()));
  for (auto it = kf.node().begin(); it != kf.node().end(); ++it) {
    const std::string name = it->first.Scalar();
    const Field key(kf.source(), it->first, kf.path() + "." + name,
                    it->first.Mark().is_null() ? kf.mark() : it->first.Mark());
    const std::optional<crowds::AgentKind> kind = crowds::KindFromName(name);
    if (!kind || (*kind == crowds::AgentKind::kStanding && !allow_standing))
      key.Fail("unknown kind (allowed: " + allowed + ")");
    const Field value(kf.source(), it->second, kf.path() + "." + name,
                      it->second.Mark().is_null() ? key.mark() : it->second.Mark());
    weights[static_cast<int>(*kind)] = ToDouble(value, Closed(0, 1e6));
  }
  if (std::accumulate(weights.begin(), weights.end(), 0.0) <= 0)
    kf.Fail("needs at least one kind with a positive weight");
  return weights;
}

/// Returns where to report spawner problems that involve the ids.
Field ParseSpawner(const Field& f, crowds::SpawnerConfig* s) {
  const MapFields m(f, {"count", "region_min_m", "region_max_m", "speed_mean_mps", "speed_sd_mps",
                        "height_mean_m", "height_sd_m", "min_leg_m", "first_id", "motion",
                        "kinds"});
  if (auto mf = m.Get("motion"))
    s->motion = ToChoice<crowds::Motion>(*mf, &crowds::MotionFromName, "scripted, social_force");
  if (auto kf = m.Get("kinds")) s->kind_weights = ToKindWeights(*kf, true);
  Read(m, "count", &s->count, IntRange{0, 2000});
  Read(m, "region_min_m", &s->region_min_m);
  Read(m, "region_max_m", &s->region_max_m);
  Read(m, "speed_mean_mps", &s->speed_mean_mps, Closed(0, 3));
  Read(m, "speed_sd_mps", &s->speed_sd_mps, Closed(0, 1));
  Read(m, "height_mean_m", &s->height_mean_m, Closed(0.8, 2.3));
  Read(m, "height_sd_m", &s->height_sd_m, Closed(0, 0.5));
  Read(m, "min_leg_m", &s->min_leg_m, Closed(0, 100));
  Read(m, "first_id", &s->first_id, IntRange{0, kMaxId});
  const Eigen::Vector2d size = s->region_max_m - s->region_min_m;
  if (!(size.x() > 0 && size.y() > 0)) {
    (m.Has("region_max_m") || !m.Has("region_min_m") ? m.At("region_max_m")
                                                     : m.At("region_min_m"))
        .Fail("region_max_m must exceed region_min_m in x and y (region_min_m " +
              XY(s->region_min_m) + ", region_max_m " + XY(s->region_max_m) + ")");
  }
  const double longest = kMinLegFraction * size.norm();
  if (s->min_leg_m > longest) {
    m.At("min_leg_m")
        .Fail(Num(s->min_leg_m) + (m.Has("min_leg_m") ? "" : " (the default)") +
              " is too long for the region: at most half its diagonal, " +
              Num(std::floor(longest * 1000) / 1000) + " m");
  }
  return m.At("first_id");
}

void ParsePerception(const Field& f, Scenario* sc) {
  const MapFields m(f, {"methods", "euclidean_clusters", "crowd_flow"});
  if (auto mf = m.Get("methods")) {
    sc->methods.clear();
    for (const Field& el : ToList(*mf, "method names (" + Join(kMethodNames) + ")")) {
      const std::string name = ToString(el);
      if (std::find(kMethodNames.begin(), kMethodNames.end(), name) == kMethodNames.end()) {
        el.Fail("unknown method \"" + name + "\" (allowed: " + Join(kMethodNames) + ")");
      }
      if (std::find(sc->methods.begin(), sc->methods.end(), name) != sc->methods.end()) {
        el.Fail("method \"" + name + "\" is listed twice");
      }
      sc->methods.push_back(name);
    }
  }
  if (auto ef = m.Get("euclidean_clusters")) {
    const MapFields e(*ef, {"max_range_m", "voxel_m", "min_point_height_m", "max_point_height_m",
                            "cluster_tolerance_m", "min_points", "merge_distance_m",
                            "min_height_m", "max_height_m", "max_footprint_m", "ground",
                            "search"});
    perception::euclidean_clusters::EuclideanClustersConfig& c = sc->euclidean_clusters;
    if (auto sf = e.Get("search")) c.search = ToChoice(*sf, kClusterSearches);
    Read(e, "max_range_m", &c.max_range_m, OpenClosed(0, 20));
    Read(e, "voxel_m", &c.voxel_m, Closed(0.01, 0.5));
    Read(e, "min_point_height_m", &c.min_point_height_m, Closed(0, 3));
    Read(e, "max_point_height_m", &c.max_point_height_m, OpenClosed(0, 5));
    Read(e, "cluster_tolerance_m", &c.cluster_tolerance_m, OpenClosed(0, 1));
    Read(e, "min_points", &c.min_points, IntRange{1, 100000});
    Read(e, "merge_distance_m", &c.merge_distance_m, Closed(0, 2));
    Read(e, "min_height_m", &c.min_height_m, Closed(0, 3));
    Read(e, "max_height_m", &c.max_height_m, OpenClosed(0, 3));
    Read(e, "max_footprint_m", &c.max_footprint_m, OpenClosed(0, 5));
    CheckLess(e, "min_point_height_m", c.min_point_height_m, "max_point_height_m",
              c.max_point_height_m);
    CheckLess(e, "min_height_m", c.min_height_m, "max_height_m", c.max_height_m);
    if (auto gf = e.Get("ground")) {
      const MapFields g(*gf, {"distance_threshold_m", "max_tilt_deg", "max_iterations",
                              "min_inlier_fraction"});
      Read(g, "distance_threshold_m", &c.ground.distance_threshold_m, OpenClosed(0, 1));
      Read(g, "max_tilt_deg", &c.ground.max_tilt_deg, Closed(0, 90));
      Read(g, "max_iterations", &c.ground.max_iterations, IntRange{1, 100000});
      Read(g, "min_inlier_fraction", &c.ground.min_inlier_fraction, Closed(0, 1));
    }
  }
  if (auto cf = m.Get("crowd_flow")) {
    const MapFields e(*cf, {"flow", "step_px", "lab_fill_radius_px", "robot_height_m",
                            "min_height_m", "max_range_m", "eps_distance_m", "eps_heading_deg",
                            "eps_speed_mps", "min_points", "min_speed_mps", "alpha_m",
                            "extension_m", "change_persistence_s", "costmap_resolution_m",
                            "costmap_extent_m"});
    perception::crowd_flow::CrowdFlowConfig& c = sc->crowd_flow;
    if (auto ff = e.Get("flow")) c.flow = ToChoice(*ff, kFlowAlgorithms);
    Read(e, "step_px", &c.step_px, IntRange{1, 64});
    Read(e, "lab_fill_radius_px", &c.lab_fill_radius_px, IntRange{1, 15});
    Read(e, "robot_height_m", &c.robot_height_m, OpenClosed(0, 3));
    Read(e, "min_height_m", &c.min_height_m, Closed(0, 1));
    Read(e, "max_range_m", &c.max_range_m, OpenClosed(0, 20));
    Read(e, "eps_distance_m", &c.dbscan.eps_distance_m, OpenClosed(0, 5));
    double heading_deg = c.dbscan.eps_heading_rad * 180.0 / M_PI;
    Read(e, "eps_heading_deg", &heading_deg, OpenClosed(0, 180));
    c.dbscan.eps_heading_rad = heading_deg * M_PI / 180.0;
    Read(e, "eps_speed_mps", &c.dbscan.eps_speed_mps, OpenClosed(0, 5));
    Read(e, "min_points", &c.dbscan.min_points, IntRange{1, 10000});
    Read(e, "min_speed_mps", &c.dbscan.min_speed_mps, Closed(0, 5));
    Read(e, "alpha_m", &c.polygon.alpha_m, OpenClosed(0, 5));
    Read(e, "extension_m", &c.polygon.extension_m, Closed(0, 10));
    Read(e, "change_persistence_s", &c.change_persistence_s, Closed(0, 60));
    Read(e, "costmap_resolution_m", &c.costmap_resolution_m, Closed(0.01, 1));
    Read(e, "costmap_extent_m", &c.costmap_extent_m, OpenClosed(0, 40));
    CheckLess(e, "min_height_m", c.min_height_m, "robot_height_m", c.robot_height_m);
  }
}

// ---------------------------------------------------------------------------------------------
// The crowd: groups, events, flows, density control and the social force parameters.

/// Where crowd problems found later (when the crowd is assembled) are reported.
struct CrowdFields {
  std::optional<Field> groups, events, flows, density;
  std::vector<Field> event_elements, group_elements, flow_elements;
  std::vector<bool> capacity_given;
};

bool InsideHall(const Eigen::Vector2d& p, const scenes::HallConfig& hall) {
  return (p.array() >= hall.min_m.array()).all() && (p.array() <= hall.max_m.array()).all();
}

/// Clips a polygon to the hall's rectangle (Sutherland–Hodgman, one side at a time).
std::vector<Eigen::Vector2d> ClipToHall(std::vector<Eigen::Vector2d> poly,
                                        const scenes::HallConfig& hall) {
  for (int axis = 0; axis < 2; ++axis)
    for (int side = 0; side < 2; ++side) {
      const double bound = side == 0 ? hall.min_m[axis] : hall.max_m[axis];
      auto inside = [&](const Eigen::Vector2d& p) { return side == 0 ? p[axis] >= bound : p[axis] <= bound; };
      std::vector<Eigen::Vector2d> out;
      for (size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d &a = poly[i], &b = poly[(i + 1) % poly.size()];
        if (inside(a)) out.push_back(a);
        if (inside(a) != inside(b)) {
          const double t = (bound - a[axis]) / (b[axis] - a[axis]);
          out.push_back(a + t * (b - a));
        }
      }
      poly = std::move(out);
    }
  return poly;
}

/// A region: {min_m, max_m}, {polygon_m} or, where allowed, {sensor_range_m} (the sensor's
/// horizontal field of view on the floor out to that range, clipped to the hall).
crowds::Region ToRegion(const Field& f, const std::string& name, const Scenario& sc,
                        bool allow_sensor) {
  std::initializer_list<std::string_view> keys_sensor = {"min_m", "max_m", "polygon_m", "sensor_range_m"};
  std::initializer_list<std::string_view> keys = {"min_m", "max_m", "polygon_m"};
  const MapFields m(f, allow_sensor ? keys_sensor : keys);
  const int forms = (m.Has("min_m") || m.Has("max_m")) + m.Has("polygon_m") + m.Has("sensor_range_m");
  if (forms != 1)
    f.Fail(std::string("give exactly one of {min_m, max_m}, {polygon_m}") +
           (allow_sensor ? " or {sensor_range_m}" : ""));
  crowds::Region r;
  r.name = name;
  const scenes::HallConfig& hall = sc.world.hall;
  if (m.Has("polygon_m")) {
    const std::vector<Field> pts = ToList(*m.Get("polygon_m"), "[x, y] points");
    if (pts.size() < 3) m.At("polygon_m").Fail("a polygon needs at least 3 points");
    for (const Field& p : pts) {
      r.polygon_m.push_back(ToXY(p));
      if (!InsideHall(r.polygon_m.back(), hall))
        p.Fail(XY(r.polygon_m.back()) + " lies outside the hall " + XY(hall.min_m) + " to " + XY(hall.max_m));
    }
    if (r.Area_m2() < 1e-3) m.At("polygon_m").Fail("the polygon has no area");
  } else if (m.Has("sensor_range_m")) {
    const double range = ToDouble(*m.Get("sensor_range_m"), OpenClosed(0, 50));
    const sim::CameraMount& cam = sc.world.camera;
    const double half_h = std::atan(std::tan(0.5 * cam.fovy_deg * M_PI / 180.0) * cam.width_px /
                                    cam.height_px);
    const double yaw = cam.yaw_deg * M_PI / 180.0;
    r.polygon_m.push_back(cam.position_m);
    for (int k = 0; k <= 8; ++k) {
      const double a = yaw - half_h + 2.0 * half_h * k / 8.0;
      r.polygon_m.push_back(cam.position_m + range * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    r.polygon_m = ClipToHall(r.polygon_m, hall);
  } else {
    const Eigen::Vector2d lo = m.Has("min_m") ? ToXY(*m.Get("min_m")) : hall.min_m;
    const Eigen::Vector2d hi = m.Has("max_m") ? ToXY(*m.Get("max_m")) : hall.max_m;
    if (!((hi - lo).array() > 0.0).all())
      m.At("max_m").Fail("max_m must exceed min_m in x and y (min_m " + XY(lo) + ", max_m " + XY(hi) + ")");
    if (!InsideHall(lo, hall) || !InsideHall(hi, hall))
      f.Fail("the box " + XY(lo) + " to " + XY(hi) + " leaves the hall " + XY(hall.min_m) + " to " + XY(hall.max_m));
    r = crowds::Region::Box(name, lo, hi);
  }
  return r;
}

std::vector<Eigen::Vector2d> ToRoute(const Field& f, const scenes::HallConfig& hall) {
  std::vector<Eigen::Vector2d> route;
  for (const Field& p : ToList(f, "[x, y] points")) {
    route.push_back(ToXY(p));
    if (!InsideHall(route.back(), hall))
      p.Fail(XY(route.back()) + " lies outside the hall " + XY(hall.min_m) + " to " + XY(hall.max_m));
  }
  return route;
}

std::vector<int> ToIds(const Field& f) {
  std::vector<int> ids;
  for (const Field& e : ToList(f, "agent ids")) ids.push_back(ToIntValue(e, IntRange{0, kMaxId}));
  return ids;
}

constexpr IntRange kGroupIds{0, 9999};  // flows number their groups from 10000

void ParseGroups(const Field& f, Scenario* sc, CrowdFields* cf) {
  for (const Field& el : ToList(f, "groups {id, agents}")) {
    const MapFields m(el, {"id", "agents"});
    crowds::GroupSpec g;
    if (!m.Has("id")) el.Fail("id is required");
    g.id = ToIntValue(*m.Get("id"), kGroupIds);
    if (!m.Has("agents")) el.Fail("agents is required (two or more agent ids)");
    g.agent_ids = ToIds(*m.Get("agents"));
    sc->world.crowd.groups.push_back(g);
    cf->group_elements.push_back(el);
  }
}

void ParseEvents(const Field& f, Scenario* sc, CrowdFields* cf) {
  static const std::map<std::string, std::vector<std::string_view>> kKeys = {
      {"split", {"group", "agents", "new_group", "route_m"}},
      {"merge", {"group", "absorb"}},
      {"stop", {"agent", "duration_s"}},
      {"join", {"agent", "group"}}};
  for (const Field& el : ToList(f, "events {time_s, type, …}")) {
    const MapFields m(el, {"time_s", "type", "group", "agents", "new_group", "route_m", "absorb",
                           "agent", "duration_s"});
    crowds::CrowdEvent e;
    if (!m.Has("time_s")) el.Fail("time_s is required");
    e.time_s = ToDouble(*m.Get("time_s"), Closed(0, 3600));
    if (!m.Has("type")) el.Fail("type is required (split, merge, stop, join)");
    const std::string type = ToString(*m.Get("type"));
    auto it = kKeys.find(type);
    if (it == kKeys.end())
      m.At("type").Fail("unknown value \"" + type + "\" (allowed: split, merge, stop, join)");
    for (std::string_view key : {"group", "agents", "new_group", "route_m", "absorb", "agent", "duration_s"})
      if (m.Has(key) && std::find(it->second.begin(), it->second.end(), key) == it->second.end())
        m.At(key).Fail("does not apply to a " + type + " event (keys: time_s, type, " + Join(it->second) + ")");
    auto need = [&](std::string_view key) {
      if (!m.Has(key)) el.Fail("a " + type + " event needs " + std::string(key));
      return *m.Get(key);
    };
    if (type == "split") {
      e.type = crowds::CrowdEvent::Type::kSplit;
      e.group = ToIntValue(need("group"), kGroupIds);
      e.agent_ids = ToIds(need("agents"));
      if (e.agent_ids.empty()) m.At("agents").Fail("name at least one agent that leaves");
      if (m.Has("new_group")) e.other_group = ToIntValue(*m.Get("new_group"), kGroupIds);
      if (m.Has("route_m")) e.route_m = ToRoute(*m.Get("route_m"), sc->world.hall);
    } else if (type == "merge") {
      e.type = crowds::CrowdEvent::Type::kMerge;
      e.group = ToIntValue(need("group"), kGroupIds);
      e.other_group = ToIntValue(need("absorb"), kGroupIds);
    } else if (type == "stop") {
      e.type = crowds::CrowdEvent::Type::kStop;
      e.agent_ids = {ToIntValue(need("agent"), IntRange{0, kMaxId})};
      Read(m, "duration_s", &e.duration_s, Closed(0, 3600));
    } else {
      e.type = crowds::CrowdEvent::Type::kJoin;
      e.agent_ids = {ToIntValue(need("agent"), IntRange{0, kMaxId})};
      e.group = ToIntValue(need("group"), kGroupIds);
    }
    sc->world.crowd.events.push_back(e);
    cf->event_elements.push_back(el);
  }
}

void ParseFlows(const Field& f, Scenario* sc, CrowdFields* cf) {
  for (const Field& el : ToList(f, "flows {name, source, sink, …}")) {
    const MapFields m(el, {"name", "source", "sink", "via_m", "rate_pps", "start_s", "stop_s",
                           "kinds", "group_share", "group_sizes", "capacity"});
    crowds::FlowSpec fl;
    if (!m.Has("name")) el.Fail("name is required");
    fl.name = ToString(*m.Get("name"));
    if (fl.name.empty()) m.At("name").Fail("must not be empty");
    for (const crowds::FlowSpec& other : sc->world.crowd.flows)
      if (other.name == fl.name) m.At("name").Fail("flow \"" + fl.name + "\" is given twice");
    if (!m.Has("source") || !m.Has("sink")) el.Fail("source and sink are required (regions)");
    fl.source = ToRegion(*m.Get("source"), fl.name + ".source", *sc, false);
    fl.sink = ToRegion(*m.Get("sink"), fl.name + ".sink", *sc, false);
    if (auto v = m.Get("via_m")) fl.via_m = ToRoute(*v, sc->world.hall);
    Read(m, "rate_pps", &fl.rate_pps, Closed(0, 50));
    Read(m, "start_s", &fl.start_s, Closed(0, 3600));
    Read(m, "stop_s", &fl.stop_s, Closed(0, 1e9));
    if (auto kf = m.Get("kinds")) fl.kind_weights = ToKindWeights(*kf, false);
    Read(m, "group_share", &fl.group_share, Closed(0, 0.95));
    if (auto gf = m.Get("group_sizes")) {
      const std::vector<double> w = ToNumbers(*gf, 5, "weights of group sizes 2 to 6", Closed(0, 1e6));
      std::copy(w.begin(), w.end(), fl.group_size_weights.begin());
      if (std::accumulate(w.begin(), w.end(), 0.0) <= 0) gf->Fail("needs a positive weight");
    }
    Read(m, "capacity", &fl.capacity, IntRange{1, 5000});
    CheckLess(m, "start_s", fl.start_s, "stop_s", fl.stop_s);
    cf->capacity_given.push_back(m.Has("capacity"));
    cf->flow_elements.push_back(el);
    sc->world.crowd.flows.push_back(std::move(fl));
  }
}

void ParseDensity(const Field& f, Scenario* sc) {
  for (const Field& el : ToList(f, "density regions {name, region, target_ppm2, flows}")) {
    const MapFields m(el, {"name", "region", "target_ppm2", "flows", "prefill"});
    crowds::DensityControl d;
    const std::string name = m.Has("name") ? ToString(*m.Get("name")) : "density" + std::to_string(sc->world.crowd.density.size());
    if (!m.Has("region")) el.Fail("region is required");
    d.region = ToRegion(*m.Get("region"), name, *sc, true);
    if (d.region.polygon_m.size() < 3 || d.region.Area_m2() < 0.1)
      m.At("region").Fail("the region has (almost) no floor inside the hall");
    if (!m.Has("target_ppm2"))
      el.Fail("target_ppm2 is required (persons per square metre, or a ramp [[t_s, ppm2], …])");
    const Field tf = *m.Get("target_ppm2");
    if (tf.node().IsSequence()) {
      for (const Field& pf : ToList(tf, "[t_s, ppm2] points")) {
        const std::vector<double> v = ToNumbers(pf, 2, "[t_s, ppm2]", Closed(0, 3600));
        if (v[1] <= 0 || v[1] > 3) pf.Fail(Num(v[1]) + " persons/m² is out of range (0, 3]");
        if (!d.schedule.empty() && v[0] <= d.schedule.back().first)
          pf.Fail("times must increase along the ramp");
        d.schedule.emplace_back(v[0], v[1]);
      }
      if (d.schedule.empty()) tf.Fail("a ramp needs at least one [t_s, ppm2] point");
      d.target_ppm2 = d.schedule.front().second;
    } else {
      d.target_ppm2 = ToDouble(tf, OpenClosed(0, 3));
    }
    if (!m.Has("flows")) el.Fail("flows is required (the names of the flows that feed it)");
    for (const Field& nf : ToList(*m.Get("flows"), "flow names")) {
      const std::string fname = ToString(nf);
      const auto& flows = sc->world.crowd.flows;
      if (std::none_of(flows.begin(), flows.end(), [&](const crowds::FlowSpec& x) { return x.name == fname; })) {
        std::vector<std::string> names;
        for (const auto& x : flows) names.push_back(x.name);
        nf.Fail("no flow is called \"" + fname + "\" (flows: " + (names.empty() ? "none" : Join(names)) + ")");
      }
      d.flows.push_back(fname);
    }
    if (d.flows.empty()) m.At("flows").Fail("name at least one flow");
    Read(m, "prefill", &d.prefill);
    sc->world.crowd.density.push_back(std::move(d));
  }
}

void ParseCrowd(const Field& f, crowds::CrowdConfig* c) {
  const MapFields m(f, {"substep_s", "projection_iterations", "warmup_s", "social_force"});
  Read(m, "substep_s", &c->substep_s, Closed(0.001, 0.1));
  Read(m, "warmup_s", &c->warmup_s, Closed(0, 600));
  Read(m, "projection_iterations", &c->projection_iterations, IntRange{0, 50});
  if (auto sf = m.Get("social_force")) {
    const MapFields s(*sf, {"relaxation_time_s", "agent_strength_m2ps2", "agent_range_m",
                            "step_time_s", "obstacle_strength_m2ps2", "obstacle_range_m",
                            "view_angle_deg", "out_of_view_weight", "max_speed_factor",
                            "group_gaze", "group_attraction", "group_repulsion",
                            "group_vision_deg", "group_safety_gap_m", "reference_radius_m",
                            "fluctuation_mps2", "keep_right_mps2"});
    crowds::SocialForceParams& p = c->social_force;
    Read(s, "relaxation_time_s", &p.relaxation_time_s, OpenClosed(0, 10));
    Read(s, "agent_strength_m2ps2", &p.agent_strength_m2ps2, Closed(0, 100));
    Read(s, "agent_range_m", &p.agent_range_m, OpenClosed(0, 5));
    Read(s, "step_time_s", &p.step_time_s, Closed(0, 10));
    Read(s, "obstacle_strength_m2ps2", &p.obstacle_strength_m2ps2, Closed(0, 1000));
    Read(s, "obstacle_range_m", &p.obstacle_range_m, OpenClosed(0, 5));
    Read(s, "view_angle_deg", &p.view_angle_deg, Closed(0, 360));
    Read(s, "out_of_view_weight", &p.out_of_view_weight, Closed(0, 1));
    Read(s, "max_speed_factor", &p.max_speed_factor, Closed(1, 3));
    Read(s, "group_gaze", &p.group_gaze, Closed(0, 100));
    Read(s, "group_attraction", &p.group_attraction, Closed(0, 100));
    Read(s, "group_repulsion", &p.group_repulsion, Closed(0, 100));
    Read(s, "group_vision_deg", &p.group_vision_deg, Closed(0, 180));
    Read(s, "group_safety_gap_m", &p.group_safety_gap_m, Closed(0, 2));
    Read(s, "reference_radius_m", &p.reference_radius_m, Closed(0, 1));
    Read(s, "fluctuation_mps2", &p.fluctuation_mps2, Closed(0, 10));
    Read(s, "keep_right_mps2", &p.keep_right_mps2, Closed(0, 10));
  }
}

/// Bodies for the flows, ids for their arrivals, and a trial assembly of the crowd so that
/// inconsistent groups and events are reported at their place in the file.
void FinishCrowd(Scenario* sc, const CrowdFields& cf, const Field& top) {
  crowds::CrowdConfig& c = sc->world.crowd;
  int max_id = 0;
  for (const crowds::AgentSpec& a : sc->world.agents) max_id = std::max(max_id, a.id);
  c.first_arrival_id = std::max(1000, (max_id / 1000 + 1) * 1000);
  sc->world.crowd_seed = StreamSeed(sc->seed, "crowd");
  for (size_t f = 0; f < c.flows.size(); ++f) {
    crowds::FlowSpec& fl = c.flows[f];
    if (!cf.capacity_given[f]) {
      // Enough bodies for everyone on the way. A fed flow keeps its share of the region full:
      // the region is crossed in about its diameter, the route in its length, so the route
      // holds length / diameter regions' worth of people (× 1.5 for slow parties). A Poisson
      // flow holds rate × transit time (walking at ≥ 0.7 m/s).
      double length = 0;
      Eigen::Vector2d at = fl.source.Centroid();
      for (const auto& v : fl.via_m) length += (v - at).norm(), at = v;
      length += (fl.sink.Centroid() - at).norm();
      double need = 1.5 * fl.rate_pps * length / 0.7;
      for (const crowds::DensityControl& d : c.density)
        if (std::count(d.flows.begin(), d.flows.end(), fl.name)) {
          double peak = d.target_ppm2;
          for (const auto& [t, ppm2] : d.schedule) peak = std::max(peak, ppm2);
          const double area = d.region.Area_m2();
          need += 1.5 * peak * area / d.flows.size() * std::max(1.0, length / std::sqrt(area));
        }
      fl.capacity = std::clamp(static_cast<int>(std::ceil(need)) + 8, 8, 5000);
    }
    std::vector<crowds::AgentSpec> pool = crowds::FlowPoolSpecs(
        fl, static_cast<int>(kMaxId + 1 + sc->world.agents.size()),
        StreamSeed(sc->seed, "flow.bodies." + fl.name));
    for (auto& s : pool) s.pool_flow = static_cast<int>(f);
    sc->world.agents.insert(sc->world.agents.end(), pool.begin(), pool.end());
  }
  try {
    crowds::CrowdConfig checked = c;
    checked.warmup_s = 0.0;  // the checks are made at construction
    crowds::Crowd trial(sc->world.agents, checked, sc->world.crowd_seed);
  } catch (const Error& e) {
    const std::string msg = e.what();
    size_t k = 0;
    if (std::sscanf(msg.c_str(), "events[%zu]", &k) == 1 && k < cf.event_elements.size())
      cf.event_elements[k].Fail(msg.substr(msg.find(':') + 2));
    int g = 0;
    if (std::sscanf(msg.c_str(), "group %d", &g) == 1)
      for (size_t i = 0; i < c.groups.size(); ++i)
        if (c.groups[i].id == g) cf.group_elements[i].Fail(msg);
    top.Fail(msg);
  }
}

/// Everything derived from the seed, once the whole file is read.
void Finish(Scenario* sc, const std::vector<PendingAgent>& pending,
            const std::optional<Field>& spawner_where) {
  // sensor.seed, when given, fixes the noise whatever the scenario seed.
  sc->sensor.seed = StreamSeed(sc->sensor_seed.value_or(sc->seed), "sensor");
  const uint64_t appearance_seed = StreamSeed(sc->seed, "appearance");
  for (size_t i = 0; i < pending.size(); ++i) {
    crowds::AgentSpec& a = sc->world.agents[i];
    Rng rng(appearance_seed ^ Mix64(static_cast<uint64_t>(a.id)));
    a.appearance = crowds::RandomAppearance(rng);
    a.second_appearance = crowds::RandomAppearance(rng);  // push_wheelchair: the seated person
    if (pending[i].shirt) a.appearance.shirt_rgb = *pending[i].shirt;
    if (pending[i].trousers) a.appearance.trousers_rgb = *pending[i].trousers;
    if (pending[i].skin) a.appearance.skin_rgb = *pending[i].skin;
    if (pending[i].hair) a.appearance.hair_rgb = *pending[i].hair;
    if (pending[i].pattern) a.appearance.pattern = *pending[i].pattern;
  }
  const crowds::SpawnerConfig& s = sc->spawner;
  if (s.count <= 0 || !spawner_where) return;
  const int64_t first = s.first_id, last = static_cast<int64_t>(s.first_id) + s.count - 1;
  for (size_t i = 0; i < pending.size(); ++i) {
    const int id = sc->world.agents[i].id;
    if (id >= first && id <= last) {
      spawner_where->Fail("spawned ids " + std::to_string(first) + " to " + std::to_string(last) +
                          " include the id " + std::to_string(id) + " of agents[" +
                          std::to_string(i) + "] (line " + std::to_string(pending[i].where.line()) +
                          "); choose a first_id past the explicit ids");
    }
  }
  std::vector<crowds::AgentSpec> spawned = crowds::SpawnAgents(s, StreamSeed(sc->seed, "spawner"));
  sc->world.agents.insert(sc->world.agents.end(), std::make_move_iterator(spawned.begin()),
                          std::make_move_iterator(spawned.end()));
}

Scenario ParseDocument(const YAML::Node& root, const std::string* source) {
  Scenario sc;
  sc.source = *source;
  const Field top(source, root, "", root.Mark().is_null() ? YAML::Mark() : root.Mark());
  const MapFields m(top, {"name", "seed", "duration_s", "frame_rate_hz", "scene", "sensor",
                          "agents", "spawner", "groups", "events", "flows", "density", "crowd",
                          "render", "perception", "scoring", "outputs", "ground_truth"});
  if (auto f = m.Get("name")) {
    sc.name = ToString(*f);
    if (sc.name.empty()) f->Fail("must not be empty");
    // The name becomes the default output folder runs/<name>.
    if (sc.name.find_first_of("/\\") != std::string::npos || sc.name == "." || sc.name == "..")
      f->Fail("\"" + sc.name + "\" cannot name a folder (no '/', '\\', '.' or '..')");
  }
  if (auto f = m.Get("seed")) sc.seed = ToUint64(*f);
  Read(m, "duration_s", &sc.duration_s, OpenClosed(0, 3600));
  Read(m, "frame_rate_hz", &sc.frame_rate_hz, OpenClosed(0, 120));
  if (auto f = m.Get("scene")) ParseScene(*f, &sc.world.hall);
  if (auto f = m.Get("sensor")) ParseSensor(*f, &sc.world.camera, &sc.sensor, &sc.sensor_seed);
  CheckSensorInHall(m.Get("sensor") ? *m.Get("sensor") : top, sc.world.camera, sc.world.hall);
  std::vector<PendingAgent> pending;
  if (auto f = m.Get("agents")) ParseAgents(*f, &sc.world.agents, &pending);
  std::optional<Field> spawner_where;
  if (auto f = m.Get("spawner")) spawner_where = ParseSpawner(*f, &sc.spawner);
  CrowdFields crowd_fields;
  if (auto f = m.Get("groups")) ParseGroups(*f, &sc, &crowd_fields);
  if (auto f = m.Get("events")) ParseEvents(*f, &sc, &crowd_fields);
  if (auto f = m.Get("flows")) ParseFlows(*f, &sc, &crowd_fields);
  if (auto f = m.Get("density")) ParseDensity(*f, &sc);
  if (auto f = m.Get("crowd")) ParseCrowd(*f, &sc.world.crowd);
  if (auto f = m.Get("render")) {
    const MapFields r(*f, {"offsamples", "numslices", "numstacks"});
    Read(r, "offsamples", &sc.world.quality.offsamples, IntRange{0, 16});
    Read(r, "numslices", &sc.world.quality.numslices, IntRange{4, 64});
    Read(r, "numstacks", &sc.world.quality.numstacks, IntRange{2, 64});
  }
  if (auto f = m.Get("perception")) ParsePerception(*f, &sc);
  if (auto f = m.Get("scoring")) {
    const MapFields s(*f, {"match_radius_m", "min_visibility", "min_visible_px",
                           "require_valid_depth"});
    Read(s, "require_valid_depth", &sc.scoring.require_valid_depth);
    Read(s, "match_radius_m", &sc.scoring.match_radius_m, OpenClosed(0, 5));
    Read(s, "min_visibility", &sc.scoring.min_visibility, Closed(0, 1));
    Read(s, "min_visible_px", &sc.scoring.min_visible_px, IntRange{0, 1000000});
  }
  if (auto f = m.Get("outputs")) {
    const MapFields o(*f, {"save_frames"});
    Read(o, "save_frames", &sc.save_frames);
  }
  if (auto f = m.Get("ground_truth")) {
    const MapFields g(*f, {"visibility"});
    Read(g, "visibility", &sc.visibility);
  }
  Finish(&sc, pending, spawner_where);
  FinishCrowd(&sc, crowd_fields, top);
  return sc;
}

/// "SOURCE:LINE:COL: " for a yaml-cpp mark (without the position when it has none).
std::string Where(const std::string& source, const YAML::Mark& mark) {
  if (mark.is_null()) return source + ": ";
  return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
         ": ";
}

}  // namespace

int Scenario::frame_count() const {
  return std::max(1, static_cast<int>(std::floor(duration_s * frame_rate_hz + 1e-9)));
}

render::FrameSourceConfig Scenario::SourceConfig() const {
  render::FrameSourceConfig c;
  c.world = world;
  c.sensor = sensor;
  c.frame_rate_hz = frame_rate_hz;
  c.visibility = visibility;
  return c;
}

scoring::CrowdScoringConfig Scenario::CrowdScoring() const {
  scoring::CrowdScoringConfig c;
  const render::Intrinsics k =
      render::Intrinsics::FromFovy(world.camera.fovy_deg, world.camera.width_px, world.camera.height_px);
  c.range_m = render::DepthSensor(sensor, k).Range().max_m;
  if (!std::isfinite(c.range_m)) c.range_m = 8.0;  // ideal: the hall's scale
  return c;
}

std::string Scenario::AgentsText() const {
  size_t pooled = 0;
  for (const crowds::AgentSpec& a : world.agents) pooled += a.motion == crowds::Motion::kPool;
  std::string s = std::to_string(world.agents.size() - pooled) + " agents";
  if (!world.crowd.flows.empty())
    s += " + " + std::to_string(pooled) + " bodies for " + std::to_string(world.crowd.flows.size()) +
         (world.crowd.flows.size() == 1 ? " flow" : " flows");
  return s;
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& source) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(yaml_text);
  } catch (const YAML::Exception& e) {
    CB_FAIL(OneLine(Where(source, e.mark) + "YAML syntax error: " + e.msg));
  }
  if (docs.size() > 1) {
    CB_FAIL(OneLine(Where(source, docs[1].Mark()) +
                    "a scenario holds one YAML document; a second one starts here (after '---')"));
  }
  const YAML::Node root = docs.empty() ? YAML::Node() : docs[0];
  try {
    return ParseDocument(root, &source);
  } catch (const YAML::Exception& e) {  // Not expected: every access is checked first.
    CB_FAIL(OneLine(Where(source, e.mark) + "YAML error: " + e.msg));
  }
  return Scenario{};  // Not reached (CB_FAIL throws); keeps -O0 -Wreturn-type quiet.
}

Scenario LoadScenarioFile(const std::filesystem::path& path) {
  return ParseScenario(ReadFile(path), path.string());
}

const std::string& DefaultScenarioYaml() {
  static const std::string text =
#include "default_scenario.inc"
      ;
  return text;
}

Scenario DefaultScenario() { return ParseScenario(DefaultScenarioYaml(), "<built-in default>"); }

}  // namespace crowdbench::apps
