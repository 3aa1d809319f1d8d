// The text of the run's JSON files (summary.json, properties.json).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace dembond {

/// `value` as indented JSON text and a newline, with every -0 written as 0: a signed zero is
/// noise of the arithmetic (e.g. minus a zero stress), and "-0.0" in a file reads as a value.
inline std::string json_text(nlohmann::json value) {
    auto unsign = [](auto& self, nlohmann::json& v) -> void {
        if (v.is_number_float() && v.get<double>() == 0.0) v = 0.0;
        else if (v.is_structured())
            for (auto& item : v) self(self, item);
    };
    unsign(unsign, value);
    return value.dump(2) + "\n";
}

}  // namespace dembond
