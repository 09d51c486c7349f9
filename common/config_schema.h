#pragma once
// The schema of a config, listed from its Serialize: every key with its type, unit, range or
// allowed values, default and meaning. docs/scenario.md's reference tables are this listing
// (`crowdbench schema`), and a test fails when the two drift apart.

#include <functional>
#include <string>
#include <vector>

#include "common/config.h"

namespace crowdbench::config {

struct SchemaRow {
  std::string section;  ///< Key path of the map holding the key ("" top, "agents[]", "sensor.kinect_v1").
  std::string key;
  std::string type;     ///< "number", "integer", "[x, y]", "one of", "map", "list of maps", …
  std::string unit;     ///< From the name's suffix: "m", "deg", "m/s", … ("" none).
  std::string range;    ///< "[0, 3]", the allowed names, or "".
  std::string default_value;
  std::string meaning;
  std::string Path() const { return section.empty() ? key : section + "." + key; }
};

/// Every key `body` visits, depth first, in declaration order.
std::vector<SchemaRow> DescribeSchema(const std::function<void(Archive&)>& body);

/// The unit a key's name carries ("height_m" → "m", "speed_mps" → "m/s"), or "".
std::string UnitOfKey(const std::string& key);

/// One Markdown table per map, headed by its key path.
std::string SchemaMarkdown(const std::vector<SchemaRow>& rows);

}  // namespace crowdbench::config
