// docs/scenario.md's reference tables are the declarations: generated from ScenarioSchema and
// checked here, so the docs cannot drift from the keys, ranges and defaults the reader applies.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "apps/scenario.h"
#include "apps/schema_doc.h"
#include "common/error.h"
#include "common/files.h"

namespace crowdbench::apps {
namespace {

TEST(SchemaDocTest, DocsTablesAreTheDeclarations) {
  const std::vector<config::SchemaRow> rows = ScenarioSchema();
  const std::string doc = ReadFile("docs/scenario.md");
  EXPECT_TRUE(UpdateSchemaBlocks(doc, rows) == doc)
      << "docs/scenario.md differs from the declarations: run "
         "./build/crowdbench schema --update docs/scenario.md";
  for (const std::string& s : SectionsWithoutBlock(doc, rows)) {
    ADD_FAILURE() << "docs/scenario.md has no schema block for \"" << s << "\"";
  }
}

TEST(SchemaDocTest, EveryKeyHasAMeaningAndEveryNumberARange) {
  for (const config::SchemaRow& r : ScenarioSchema()) {
    EXPECT_FALSE(r.meaning.empty()) << r.Path() << " has no meaning";
    if (r.type == "number" || r.type == "integer") {
      EXPECT_FALSE(r.range.empty()) << r.Path();
    }
  }
}

TEST(SchemaDocTest, BlocksNamingUnknownMapsAreRefused) {
  const std::string doc = "x\n<!-- schema: sensor.kinect_v3 -->\n<!-- /schema -->\n";
  EXPECT_THROW(UpdateSchemaBlocks(doc, ScenarioSchema()), Error);
  EXPECT_THROW(UpdateSchemaBlocks("<!-- schema: sensor -->\nno end\n", ScenarioSchema()), Error);
}

/// The required keys of a list's elements, so that an element holding one more key is read.
std::map<std::string, std::map<std::string, std::string>> kRequired = {
    {"agents", {{"path_m", "[[3, 0]]"}}},
    {"groups", {{"id", "1"}, {"agents", "[1, 2]"}}},
    {"events", {{"time_s", "1"}, {"type", "stop"}, {"agent", "1"}}},
    {"flows", {{"name", "f"}, {"source", "{min_m: [0, 0], max_m: [1, 1]}"}, {"sink", "{min_m: [5, 0], max_m: [6, 1]}"}}},
    {"density", {{"region", "{min_m: [0, 0], max_m: [1, 1]}"}, {"target_ppm2", "1"}, {"flows", "[f]"}}},
};

/// The integer after the decimal `text`, exact past 64 bits ("18446744073709551615" gives
/// "18446744073709551616"; through a double and long long that was undefined behaviour).
std::string PlusOne(const std::string& text) {
  if (text[0] == '-') return std::to_string(std::stoll(text) + 1);
  std::string s = text;
  for (size_t i = s.size(); i-- > 0;) {
    if (s[i] != '9') {
      ++s[i];
      return s;
    }
    s[i] = '0';
  }
  return "1" + s;
}

// Every numeric key of the schema is held to its declared range by the reader: a value just
// past the upper end of the range, written at the key's path, is refused naming that path and
// that range. (Keys inside lists are written into the first element of a one-element list,
// beside the element's required keys.)
TEST(SchemaDocTest, TheReaderEnforcesEveryDeclaredRange) {
  int checked = 0;
  for (const config::SchemaRow& r : ScenarioSchema()) {
    if ((r.type != "number" && r.type != "integer") || r.range.empty() || r.range[0] == 'e') continue;
    const std::string path = r.Path();
    // Build nested YAML for the path: "a.b[].c" → a: {b: [{c: V}]}.
    const size_t comma = r.range.find(", ");
    const std::string hi_text = r.range.substr(comma + 2, r.range.size() - comma - 3);
    const double hi = std::stod(hi_text);
    const std::string value = r.type == "integer" ? PlusOne(hi_text)
                                                  : config::Num(hi + (hi == 0 ? 1 : std::abs(hi)));
    std::string yaml = value, rest = path;
    std::vector<std::string> parts;
    for (size_t at; (at = rest.find('.')) != std::string::npos;) {
      parts.push_back(rest.substr(0, at));
      rest = rest.substr(at + 1);
    }
    parts.push_back(rest);
    for (size_t k = parts.size(); k-- > 0;) {
      const bool list = parts[k].size() > 2 && parts[k].substr(parts[k].size() - 2) == "[]";
      const std::string key = list ? parts[k].substr(0, parts[k].size() - 2) : parts[k];
      if (list) {
        std::string element = yaml.substr(1, yaml.size() - 2);  // the map's inside
        for (const auto& [rk, rv] : kRequired[key]) {
          if (k + 1 < parts.size() && parts[k + 1] == rk) continue;
          element += ", " + rk + ": " + rv;
        }
        yaml = "{" + key + ": [{" + element + "}]}";
      } else {
        yaml = "{" + key + ": " + yaml + "}";
      }
    }
    std::string message;
    try {
      ParseScenario(yaml, "t.yaml");
    } catch (const Error& e) {
      message = e.what();
    }
    std::string shown = path;
    for (size_t at; (at = shown.find("[]")) != std::string::npos;) shown.replace(at, 2, "[0]");
    EXPECT_NE(message.find(shown + ": " + value + " is out of range " + r.range), std::string::npos)
        << yaml << "\n  gave: " << message;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

}  // namespace
}  // namespace crowdbench::apps
