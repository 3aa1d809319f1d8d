// The one place where the engine chooses its kernels: the AVX-512 ones where the build targets
// a processor with AVX-512F, VL and DQ (DEMBOND_AVX512, core/avx512.hpp), else the stand-ins of
// no_simd.hpp, which take no item, so that the scalar loops do all. The fast path's phases
// (fast/) and the servos' plant (servo_plant.cpp) call them as simd::..., with no #if of their
// own; both sets have the same names and signatures.
#pragma once

#include "core/avx512.hpp"

#if DEMBOND_AVX512
#include "engine/fast/bonds_avx512.hpp"
#include "engine/fast/contacts_avx512.hpp"
#include "engine/fast/integration_avx512.hpp"
#include "engine/servo_plant_avx512.hpp"
namespace dembond::simd {
inline constexpr bool kAvailable = true;
}  // namespace dembond::simd
#else
#include "engine/no_simd.hpp"
#endif
