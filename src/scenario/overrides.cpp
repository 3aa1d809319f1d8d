// `--set` overrides (src/scenario/overrides.hpp).
#include "scenario/overrides.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "dembond/scenario.hpp"
#include "scenario/input_files.hpp"
#include "scenario/table_reader.hpp"

namespace dembond::scenario_detail {

namespace {

std::vector<std::string> split_path(const std::string& path) {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : path) {
        if (c == '.') { parts.push_back(cur); cur.clear(); }
        else cur += c;
    }
    parts.push_back(cur);
    return parts;
}

}  // namespace

void apply_override(toml::table& root, const std::string& line, const std::string& file) {
    const auto eq = line.find('=');
    auto bad = [&](const std::string& msg) { throw ScenarioError(file, 0, "--set " + line, msg); };
    if (eq == std::string::npos || eq == 0) bad("expected key.path=value");
    try {
        input::require_utf8(line, file);
    } catch (const ScenarioError&) {
        bad("not valid UTF-8");
    }
    // control characters: TOML refuses them in strings, and a bare word became one (found by
    // the fuzzer: the literal-string fallback below threw toml's parse_error, not ours)
    for (const char c : line)
        if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7F)
            bad(fmt::format("a control character (0x{:02X}): not allowed in a key or value", static_cast<unsigned char>(c)));
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    while (!key.empty() && key.back() == ' ') key.pop_back();
    while (!value.empty() && value.front() == ' ') value.erase(value.begin());
    // The value's source is the override itself, so that an error in it names "--set KEY=VALUE"
    // where an error in the file names FILE:LINE (TableReader::file_of, line_of).
    const std::string origin = override_origin(line);
    // the key's parts and the value's nesting bounded as in a file (input::max_key_depth), before
    // the parser and the loop below: each part becomes a nested table
    const auto parts = split_path(key);
    try {
        input::require_bounded_depth("v = " + value, file);
    } catch (const ScenarioError&) {
        bad(fmt::format("the value is nested deeper than {} levels", input::max_key_depth));
    }
    if (parts.size() > static_cast<std::size_t>(input::max_key_depth))
        bad(fmt::format("a key of {} parts: at most {}", parts.size(), input::max_key_depth));
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + value, origin);
    } catch (const toml::parse_error&) {
        // a bare word is a string: as a literal string if it can be one, else without a source
        try {
            if (value.find('\'') == std::string::npos) parsed = toml::parse("v = '" + value + "'", origin);
            else parsed = toml::table{{"v", value}};
        } catch (const toml::parse_error& e) {
            bad(fmt::format("not a TOML value: {}", e.description()));
        }
    }
    toml::node* node = &root;
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        const std::string& p = parts[k];
        if (toml::table* t = node->as_table()) {
            if (!t->contains(p)) t->insert(p, toml::table{});
            node = t->get(p);
        } else if (toml::array* a = node->as_array()) {
            toml::node* found = nullptr;
            if (!p.empty() && std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; })) {
                // at most 9 digits: std::stoul threw out_of_range on a longer index
                const std::size_t idx = p.size() <= 9 ? std::stoul(p) : SIZE_MAX;
                if (idx < a->size()) found = a->get(idx);
            } else {
                for (auto& e : *a)
                    if (auto* et = e.as_table(); et && et->get("name") && et->get("name")->value_or(std::string()) == p)
                        found = &e;
            }
            if (!found) bad(fmt::format("no element \"{}\" in {}", p, parts[k - 1]));
            node = found;
        } else {
            bad(fmt::format("\"{}\" is not a table", p));
        }
    }
    toml::table* target = node->as_table();
    if (!target) bad("the parent of the last key is not a table");
    // moved, not copied: a node's move keeps its source (the override), a copy does not
    parsed.get("v")->visit([&](auto&& value_node) { target->insert_or_assign(parts.back(), std::move(value_node)); });
}

}  // namespace dembond::scenario_detail
