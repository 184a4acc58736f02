// Umbrella header for the rods wire protocol codec (see proto/PROTOCOL.md).
#pragma once

#include "rods/proto/encode.hpp"
#include "rods/proto/error.hpp"
#include "rods/proto/json.hpp"
#include "rods/proto/limits.hpp"
#include "rods/proto/line_reader.hpp"
#include "rods/proto/method_table.hpp"
#include "rods/proto/request.hpp"
#include "rods/proto/response.hpp"
#include "rods/proto/schema.hpp"
