#include "rods/simd.hpp"

#include <stdexcept>

#include "environment_setting.hpp"

namespace rods {
namespace {

constinit EnvironmentSetting<SimdLevel> current_level("RODS_SIMD");

}  // namespace

bool simd_supported(SimdLevel level) {
  switch (level) {
    case SimdLevel::kScalar: return true;
    case SimdLevel::kAvx2: return __builtin_cpu_supports("avx2");
    case SimdLevel::kAvx512: return __builtin_cpu_supports("avx512f");
  }
  return false;
}

std::string simd_name(SimdLevel level) {
  switch (level) {
    case SimdLevel::kScalar: return "scalar";
    case SimdLevel::kAvx2: return "avx2";
    case SimdLevel::kAvx512: return "avx512";
  }
  return "?";
}

SimdLevel resolve_simd(std::string_view choice) {
  auto require = [&](SimdLevel level) {
    if (!simd_supported(level)) {
      throw std::invalid_argument("simd '" + std::string(choice) + "': this CPU has no " +
                                  simd_name(level) + "; use off or auto");
    }
    return level;
  };
  if (choice == "off" || choice == "scalar") return SimdLevel::kScalar;
  if (choice == "avx2") return require(SimdLevel::kAvx2);
  if (choice == "avx512") return require(SimdLevel::kAvx512);
  if (choice == "auto") {
    if (simd_supported(SimdLevel::kAvx512)) return SimdLevel::kAvx512;
    if (simd_supported(SimdLevel::kAvx2)) return SimdLevel::kAvx2;
    return SimdLevel::kScalar;
  }
  throw std::invalid_argument("simd '" + std::string(choice) +
                              "' is not one of off, avx2, avx512, auto");
}

SimdLevel simd_level() {
  return current_level.get([](std::string_view choice) { return resolve_simd(choice); });
}

void set_simd(SimdLevel level) {
  if (!simd_supported(level)) {
    throw std::invalid_argument("simd " + simd_name(level) + ": not supported by this CPU");
  }
  current_level.set(level);
}

}  // namespace rods
