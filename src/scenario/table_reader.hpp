// A checked view of one TOML table: typed getters that validate ranges and report
// errors as "FILE:LINE: KEY: expected ..., got ...", and a final check that names every
// key the reader did not use (an unknown key is an error, not silently ignored).
#pragma once

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string_view>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "dembond/scenario.hpp"
#include "dembond/vec2.hpp"

namespace dembond::scenario_detail {

/// A closed or open numeric range with its unit, for checks and messages.
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false, hi_open = false;
    const char* unit = "";
    /// inf and -inf are refused unless this is set: a physical value is finite (kn = inf passed).
    bool infinite_ok = false;

    static Range positive(const char* unit) { return {0.0, INFINITY, true, false, unit}; }
    static Range non_negative(const char* unit) { return {0.0, INFINITY, false, false, unit}; }
    static Range any(const char* unit) { return {-INFINITY, INFINITY, false, false, unit}; }
    /// Any number, -inf and inf included (an unbounded side of a box).
    static Range unbounded(const char* unit) { return {-INFINITY, INFINITY, false, false, unit, true}; }
    static Range closed(double lo, double hi, const char* unit) { return {lo, hi, false, false, unit}; }
    static Range half_open(double lo, double hi, const char* unit) { return {lo, hi, false, true, unit}; }
    bool contains(double v) const;
    std::string describe() const;
};

/// The source name given to a value set by `--set KEY=VALUE`: errors in it name the override
/// instead of a file and line.
inline std::string override_origin(const std::string& assignment) { return "--set " + assignment; }
inline bool is_override_origin(std::string_view source) { return source.rfind("--set ", 0) == 0; }

/// Parses a TOML file: a regular file of at most 16 MiB, valid UTF-8. Throws ScenarioError
/// naming the file (and the line of a syntax error).
toml::table parse_toml_file(const std::filesystem::path& file);

class TableReader {
public:
    TableReader(const toml::table& table, std::string prefix, const std::string& file);

    const std::string& file() const { return file_; }
    std::string key_path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
    int line_of(const std::string& key) const;
    /// The file that holds the key (the scenario, or one it extends); this table's if absent.
    std::string file_of(const std::string& key) const;
    int line() const;
    bool has(const std::string& key) const;
    bool is_array(const std::string& key) const;
    [[noreturn]] void fail(const std::string& key, const std::string& message) const;

    double number(const std::string& key, double fallback, const Range& range);
    double required_number(const std::string& key, const Range& range);
    std::optional<double> optional_number(const std::string& key, const Range& range);
    std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi);
    std::optional<std::int64_t> optional_integer(const std::string& key, std::int64_t lo, std::int64_t hi);
    bool boolean(const std::string& key, bool fallback);
    std::string string(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed = {});
    Vec2 vec2(const std::string& key, Vec2 fallback, const char* unit);
    std::vector<double> numbers(const std::string& key, const Range& range);
    std::vector<std::string> strings(const std::string& key);
    /// A number or a table {min, max}: uniform between them.
    Distribution distribution(const std::string& key, Distribution fallback, const Range& range);

    std::optional<TableReader> table(const std::string& key);
    std::vector<TableReader> array_of_tables(const std::string& key);

    /// Throws if the table has a key no getter asked for.
    void finish() const;

private:
    const toml::node* get(const std::string& key);
    const toml::table& table_;
    std::string prefix_;
    std::string file_;
    std::set<std::string> used_;
};

}  // namespace dembond::scenario_detail
