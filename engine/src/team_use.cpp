#include "rods/team_use.hpp"

#include <stdexcept>

#include "environment_setting.hpp"

namespace rods {
namespace {

constinit EnvironmentSetting<TeamUse> current_use("RODS_TEAM");

}  // namespace

TeamUse resolve_team_use(std::string_view choice) {
  if (choice == "auto") return TeamUse::kMeasured;
  if (choice == "always") return TeamUse::kAlways;
  throw std::invalid_argument("team use '" + std::string(choice) + "' is not one of auto, always");
}

TeamUse team_use() {
  return current_use.get([](std::string_view choice) { return resolve_team_use(choice); });
}

void set_team_use(TeamUse use) { current_use.set(use); }

std::string team_use_name(TeamUse use) { return use == TeamUse::kAlways ? "always" : "auto"; }

}  // namespace rods
