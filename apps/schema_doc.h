#pragma once
// The reference tables of docs/scenario.md, generated from the declarations (ScenarioSchema).
// A document marks each generated block with the key paths of the maps it lists:
//
//   <!-- schema: sensor sensor.kinect_v1 -->
//   …tables, replaced on update…
//   <!-- /schema -->
//
// `crowdbench schema --update docs/scenario.md` rewrites the blocks; a test fails when the
// document's blocks differ from the declarations or leave a map out.

#include <string>
#include <vector>

#include "common/config_schema.h"

namespace crowdbench::apps {

/// `doc` with every schema block regenerated from `rows`.
/// @throws Error naming a block that lists a map no row belongs to, or an unclosed block.
std::string UpdateSchemaBlocks(const std::string& doc, const std::vector<config::SchemaRow>& rows);

/// The maps of `rows` that no block of `doc` lists.
std::vector<std::string> SectionsWithoutBlock(const std::string& doc,
                                              const std::vector<config::SchemaRow>& rows);

}  // namespace crowdbench::apps
