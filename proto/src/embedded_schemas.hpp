// The description files compiled into the library (internal). The definition is generated at
// build time by proto/cmake/embed_schemas.cmake from proto/methods/*.json and
// proto/notifications/*.json.
#pragma once

#include <span>

#include "rods/proto/method_table.hpp"

namespace rods::proto::detail {

std::span<const SchemaFile> embedded_schema_files();

}  // namespace rods::proto::detail
