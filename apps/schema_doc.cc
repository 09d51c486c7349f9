#include "apps/schema_doc.h"

#include <algorithm>
#include <sstream>

#include "common/error.h"

namespace crowdbench::apps {
namespace {

constexpr std::string_view kOpen = "<!-- schema:";
constexpr std::string_view kClose = "<!-- /schema -->";

struct Block {
  size_t body_begin, body_end;        ///< The generated text between the two markers.
  std::vector<std::string> sections;  ///< Maps the block lists.
  int line;                           ///< Of the opening marker.
};

std::vector<Block> FindBlocks(const std::string& doc) {
  std::vector<Block> blocks;
  size_t at = 0;
  while ((at = doc.find(kOpen, at)) != std::string::npos) {
    const size_t end_of_marker = doc.find("-->", at);
    const int line = 1 + static_cast<int>(std::count(doc.begin(), doc.begin() + at, '\n'));
    CB_CHECK(end_of_marker != std::string::npos, "line " << line << ": unclosed schema marker");
    Block b;
    b.line = line;
    std::istringstream names(doc.substr(at + kOpen.size(), end_of_marker - at - kOpen.size()));
    for (std::string s; names >> s;) b.sections.push_back(s == "." ? "" : s);
    b.body_begin = doc.find('\n', end_of_marker) + 1;
    b.body_end = doc.find(kClose, b.body_begin);
    CB_CHECK(b.body_end != std::string::npos, "line " << line << ": schema block without " << kClose);
    blocks.push_back(b);
    at = b.body_end;
  }
  return blocks;
}

}  // namespace

std::string UpdateSchemaBlocks(const std::string& doc, const std::vector<config::SchemaRow>& rows) {
  std::string out;
  size_t copied = 0;
  for (const Block& b : FindBlocks(doc)) {
    std::vector<config::SchemaRow> chosen;
    for (const std::string& s : b.sections) {
      size_t n = 0;
      for (const config::SchemaRow& r : rows) {
        if (r.section == s) chosen.push_back(r), ++n;
      }
      CB_CHECK(n > 0, "line " << b.line << ": schema block lists \"" << s
                               << "\", which is no map of the scenario");
    }
    out += doc.substr(copied, b.body_begin - copied);
    out += config::SchemaMarkdown(chosen);
    copied = b.body_end;
  }
  return out + doc.substr(copied);
}

std::vector<std::string> SectionsWithoutBlock(const std::string& doc,
                                              const std::vector<config::SchemaRow>& rows) {
  std::vector<std::string> listed;
  for (const Block& b : FindBlocks(doc)) listed.insert(listed.end(), b.sections.begin(), b.sections.end());
  std::vector<std::string> missing;
  for (const config::SchemaRow& r : rows) {
    if (std::count(listed.begin(), listed.end(), r.section) == 0 &&
        std::count(missing.begin(), missing.end(), r.section) == 0) {
      missing.push_back(r.section);
    }
  }
  return missing;
}

}  // namespace crowdbench::apps
