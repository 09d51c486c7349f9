#pragma once
// The one YAML reader of the bench: fills any config struct with Serialize(config::Archive&)
// from a YAML document, rejecting unknown and duplicate keys, wrong types and values out of
// range with one line "SOURCE:LINE:COL: KEY.PATH: what is wrong".
//
// The cost of a document is bounded before it is read (YamlLimits): its size, its nesting depth
// and the number of nodes it holds once every alias is expanded are measured in one pass over
// the parser's events, in time linear in the text, and a document over a limit is refused with
// the limit in the message. Reading is then linear in the number of nodes.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "common/config.h"

namespace crowdbench::config {

struct YamlLimits {
  size_t max_bytes = 4u << 20;      ///< Text size (a 2 000-agent scenario is ≈ 200 kB).
  int max_depth = 32;               ///< Nesting of maps and lists (the schema needs 6).
  size_t max_nodes = 1'000'000;     ///< Nodes with every alias expanded (20 000 agents ≈ 160 000).
  size_t max_list = 20'000;         ///< Elements of one list.
};

/// A parsed document and where each of its key paths stands in the text.
class YamlDocument {
 public:
  /// Parses `text` (named `source` in messages) within `limits`.
  /// @throws crowdbench::Error "SOURCE:LINE:COL: YAML syntax error: …", or naming the limit.
  YamlDocument(const std::string& text, std::string source, const YamlLimits& limits = {});

  /// Reads the document's top-level map into the keys `body` visits.
  /// @throws crowdbench::Error with the file position and key path of the first problem.
  void Read(const std::function<void(Archive&)>& body);

  /// "SOURCE:LINE:COL" of the value at `key_path` (or of its nearest ancestor the document
  /// gives; the source alone when none). Paths as the reader names them: "agents[2].id".
  std::string Where(const std::string& key_path) const;
  /// Whether the document gives the value at `key_path`.
  bool Gives(const std::string& key_path) const { return marks_.count(key_path) > 0; }
  /// Throws "WHERE: KEY_PATH: message" for a problem a later stage found at `key_path`.
  [[noreturn]] void FailAt(const std::string& key_path, const std::string& message) const;

  const std::string& source() const { return source_; }
  const YamlLimits& limits() const { return limits_; }
  const YAML::Node& root() const { return root_; }

  /// Internal: records where a key path stands (the reader calls it).
  void Remember(const std::string& key_path, const YAML::Mark& mark);

 private:
  std::string source_;
  YamlLimits limits_;
  YAML::Node root_;
  std::map<std::string, YAML::Mark> marks_;
};

/// Reads `config` from a YAML text (a config of one module, e.g. in a test or a plugin's
/// parameters). @throws crowdbench::Error as YamlDocument::Read.
template <typename T>
void ReadYaml(const std::string& text, const std::string& source, T* config) {
  YamlDocument doc(text, source);
  doc.Read([config](Archive& a) { config->Serialize(a); });
}

}  // namespace crowdbench::config
