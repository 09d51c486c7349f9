#include "common/config_schema.h"

#include <array>
#include <utility>

namespace crowdbench::config {
namespace {

std::string NumbersText(std::span<const double> v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

/// Lists the keys of one level and, through sections and lists, of those below.
class SchemaWriter final : public Archive {
 public:
  SchemaWriter(std::string section, std::vector<SchemaRow>* rows)
      : section_(std::move(section)), rows_(rows) {}
  Mode mode() const override { return Mode::kDescribe; }

  void Visit(const Key& k, double* v, const Range& range) override {
    Row(k, "number", range.Str(), Num(*v));
  }
  void Visit(const Key& k, int* v, const IntRange& range) override {
    Row(k, "integer", range.Str(), std::to_string(*v));
  }
  void Visit(const Key& k, uint64_t* v) override {
    Row(k, "integer", "[0, 18446744073709551615]", std::to_string(*v));
  }
  void Visit(const Key& k, bool* v) override { Row(k, "boolean", "", *v ? "true" : "false"); }
  void Visit(const Key& k, std::string* v) override { Row(k, "string", "", *v); }
  void VisitNumbers(const Key& k, std::span<double> v, const Range& range,
                    std::string_view shape) override {
    Row(k, std::string(shape), "each in " + range.Str(), NumbersText(v));
  }
  void VisitChoice(const Key& k, size_t* index, std::span<const std::string_view> names) override {
    Row(k, "name", Join(names), *index < names.size() ? std::string(names[*index]) : "");
  }
  void VisitPoints(const Key& k, std::vector<Eigen::Vector2d>* v, const Range& range) override {
    Row(k, "list of [x, y]", "each in " + range.Str(), v->empty() ? "[]" : "…");
  }
  void VisitIntegers(const Key& k, std::vector<int>* v, const IntRange& range) override {
    std::string d = "[";
    for (size_t i = 0; i < v->size(); ++i) d += (i ? ", " : "") + std::to_string((*v)[i]);
    Row(k, "list of integers", "each in " + range.Str(), d + "]");
  }
  void VisitNames(const Key& k, std::vector<std::string>* v) override {
    Row(k, "list of names", "", "[" + Join(*v) + "]");
  }
  void VisitNumberOrRamp(const Key& k, double* v, std::vector<std::pair<double, double>>*,
                         const Range& t_range, const Range& range) override {
    Row(k, "number, or ramp [[t, value], …]", range.Str() + "; t in " + t_range.Str(), Num(*v));
  }
  void VisitSection(const Key& k, const std::function<void(Archive&)>& body) override {
    Row(k, "map", "", "");
    SchemaWriter inner(Child(k.name), rows_);
    body(inner);
  }
  void VisitList(const Key& k, ListAccess& list) override {
    Row(k, "list of maps", "", "[]");
    list.Resize(1);
    SchemaWriter inner(Child(k.name) + "[]", rows_);
    list.Element(inner, 0);
  }
  bool Given(std::string_view) const override { return false; }
  std::string Path() const override { return section_; }
  void Fail(std::string_view, const std::string&) override {}
  void FailHere(const std::string&) override {}

 private:
  std::string Child(std::string_view key) const {
    return section_.empty() ? std::string(key) : section_ + "." + std::string(key);
  }
  void Row(const Key& k, std::string type, std::string range, std::string default_value) {
    SchemaRow r;
    r.section = section_;
    r.key = k.name;
    r.type = std::move(type);
    r.unit = UnitOfKey(r.key);
    r.range = std::move(range);
    r.default_value = k.default_text.empty() ? std::move(default_value) : std::string(k.default_text);
    r.meaning = k.meaning;
    rows_->push_back(std::move(r));
  }

  std::string section_;
  std::vector<SchemaRow>* rows_;
};

std::string Cell(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out.empty() ? "" : out;
}

}  // namespace

std::vector<SchemaRow> DescribeSchema(const std::function<void(Archive&)>& body) {
  std::vector<SchemaRow> rows;
  SchemaWriter w("", &rows);
  body(w);
  return rows;
}

std::string UnitOfKey(const std::string& key) {
  // Longest suffixes first: "_m2ps2" before "_m", "_mps2" before "_mps".
  static const std::array<std::pair<std::string_view, std::string_view>, 11> kUnits{{
      {"_m2ps2", "m²/s²"}, {"_mps2", "m/s²"}, {"_ppm2", "persons/m²"}, {"_mps", "m/s"},
      {"_pps", "persons/s"}, {"_deg", "deg"}, {"_rad", "rad"}, {"_hz", "Hz"}, {"_px", "px"},
      {"_s", "s"}, {"_m", "m"}}};
  for (const auto& [suffix, unit] : kUnits) {
    if (key.size() > suffix.size() && key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return std::string(unit);
    }
  }
  return "";
}

std::string SchemaMarkdown(const std::vector<SchemaRow>& rows) {
  // Sections in the order they first appear, each with its own table.
  std::vector<std::string> sections;
  for (const SchemaRow& r : rows) {
    bool seen = false;
    for (const std::string& s : sections) seen = seen || s == r.section;
    if (!seen) sections.push_back(r.section);
  }
  std::string out;
  for (const std::string& s : sections) {
    out += "#### `" + (s.empty() ? std::string("(top level)") : s) + "`\n\n";
    out += "| key | type | unit | range / allowed | default | meaning |\n";
    out += "|---|---|---|---|---|---|\n";
    for (const SchemaRow& r : rows) {
      if (r.section != s) continue;
      out += "| `" + r.key + "` | " + Cell(r.type) + " | " + Cell(r.unit) + " | " + Cell(r.range) +
             " | " + (r.default_value.empty() ? "" : "`" + Cell(r.default_value) + "`") + " | " +
             Cell(r.meaning) + " |\n";
    }
    out += "\n";
  }
  return out;
}

}  // namespace crowdbench::config
