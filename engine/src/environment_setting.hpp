// A process-wide execution setting (the SIMD level, the team use) taken from an environment
// variable at first use, unless the program set it first. Both settings change no result, so
// they live outside Params; this is the one place that reads and caches them.
#pragma once

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace rods {

// An enum setting stored as its int value; kUnresolved until first use or set.
template <class Enum>
class EnvironmentSetting {
 public:
  constexpr explicit EnvironmentSetting(const char* variable) : variable_(variable) {}  // constant-initialized

  // The value in use: `resolve(text)` of the variable (or of "auto" when it is unset or empty)
  // at first use. A value resolve refuses throws std::invalid_argument naming the variable.
  template <class Resolve>
  Enum get(Resolve&& resolve) {
    int value = current_.load(std::memory_order_relaxed);
    if (value == kUnresolved) {
      const char* env = std::getenv(variable_);
      try {
        value = static_cast<int>(resolve(env != nullptr && *env != '\0' ? env : "auto"));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("environment variable ") + variable_ + ": " + e.what());
      }
      current_.store(value, std::memory_order_relaxed);
    }
    return static_cast<Enum>(value);
  }
  void set(Enum value) { current_.store(static_cast<int>(value), std::memory_order_relaxed); }

 private:
  static constexpr int kUnresolved = -1;
  const char* variable_;
  std::atomic<int> current_{kUnresolved};
};

}  // namespace rods
