// Fuzz targets (docs/reliability.md, "Fuzzing"): the scenario reader and the CSV packing
// reader, fed arbitrary bytes. Each either accepts the input or throws ScenarioError (a
// message naming file and line); anything else (a crash, a sanitizer report, another
// exception) is a finding: the target aborts. Used by the libFuzzer drivers
// (-DDEMBOND_FUZZ=ON, scripts/fuzz) and by the corpus replay run by ctest.
#pragma once

#include <cstddef>
#include <cstdint>

namespace dembond::fuzz {

/// The bytes as a scenario file (load_scenario), in a private temporary folder; after a line
/// `%%` the rest are --set lines, one per line.
int scenario(const std::uint8_t* data, std::size_t size);
/// The bytes as a packing file (generate_from_file).
int packing(const std::uint8_t* data, std::size_t size);

}  // namespace dembond::fuzz
