// `--set key.path=value`: one override applied to a parsed TOML document, as `dembond run`,
// `check`, `sweep` and `calibrate` take them (docs/scenario.md, "Overrides").
#pragma once

#include <string>

#include <toml++/toml.h>

namespace dembond::scenario_detail {

/// Applies "a.b.c=value" to `root`. A path component that meets an array of tables selects an
/// element by index or by its `name`. Throws ScenarioError naming `file` and "--set LINE".
void apply_override(toml::table& root, const std::string& line, const std::string& file);

}  // namespace dembond::scenario_detail
