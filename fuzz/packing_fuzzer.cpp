// libFuzzer driver for the CSV packing reader (-DDEMBOND_FUZZ=ON with clang; scripts/fuzz).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return dembond::fuzz::packing(data, size);
}
