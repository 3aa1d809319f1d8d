// Reading a JSON file a run wrote (summary.json, properties.json) where a missing or broken
// one is not an error of its own: the caller sees an empty object.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace dembond {

/// The parsed file, or an empty object if it is missing or not valid JSON.
inline nlohmann::json read_json_or_empty(const std::filesystem::path& p) {
    std::ifstream in(p);
    if (!in) return nlohmann::json::object();
    try {
        return nlohmann::json::parse(in);
    } catch (const std::exception&) {
        return nlohmann::json::object();
    }
}

}  // namespace dembond
