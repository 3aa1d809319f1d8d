// Names of the bond break modes, as written to the break log (docs/output-format.md).
#include "dembond/materials.hpp"

namespace dembond {

const char* to_string(BreakMode mode) {
    switch (mode) {
        case BreakMode::tension: return "tension";
        case BreakMode::shear: return "shear";
        case BreakMode::mixed: return "mixed";
    }
    return "unknown";
}

}  // namespace dembond
