#include "rods/proto/json.hpp"

namespace rods::proto {

std::string dump_compact(const Json& value) {
  return value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace rods::proto
