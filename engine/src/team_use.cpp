#include "rods/team_use.hpp"

#include <atomic>
#include <cstdlib>
#include <stdexcept>

namespace rods {
namespace {

constexpr int kUnresolved = -1;
std::atomic<int> current_use{kUnresolved};

}  // namespace

TeamUse resolve_team_use(std::string_view choice) {
  if (choice == "auto") return TeamUse::kMeasured;
  if (choice == "always") return TeamUse::kAlways;
  throw std::invalid_argument("team use '" + std::string(choice) + "' is not one of auto, always");
}

TeamUse team_use() {
  int use = current_use.load(std::memory_order_relaxed);
  if (use == kUnresolved) {
    const char* env = std::getenv("RODS_TEAM");
    try {
      use = static_cast<int>(resolve_team_use(env != nullptr && *env != '\0' ? env : "auto"));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("environment variable RODS_TEAM: ") + e.what());
    }
    current_use.store(use, std::memory_order_relaxed);
  }
  return static_cast<TeamUse>(use);
}

void set_team_use(TeamUse use) { current_use.store(static_cast<int>(use), std::memory_order_relaxed); }

std::string team_use_name(TeamUse use) { return use == TeamUse::kAlways ? "always" : "auto"; }

}  // namespace rods
