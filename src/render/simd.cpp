#include "render/simd.h"

namespace vol2::simd {

const Kernels* kernels() {
  static const Kernels* k = __builtin_cpu_supports("avx2") ? avx2Kernels() : nullptr;
  return k;
}

}  // namespace vol2::simd
