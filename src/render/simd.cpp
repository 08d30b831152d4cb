#include "render/simd.h"

namespace vol2::simd {

const Kernels* kernels(int lanes) {
  static const bool avx2 = __builtin_cpu_supports("avx2"), avx512 = __builtin_cpu_supports("avx512f");
  if (lanes == 16 || (lanes == 0 && avx512)) return avx512 ? avx512Kernels() : nullptr;
  return avx2 ? avx2Kernels() : nullptr;
}

}  // namespace vol2::simd
