#pragma once
// Which source tree this binary came from (git describe at configure time), e.g.
// "rods-1.0.0-7ba3b2f0c1d2". Defined in one generated translation unit (engine/src/build_id.cpp.in)
// so that a new commit recompiles that file alone, not everything that links the engine.

#include <string_view>

namespace rods {

std::string_view build_id() noexcept;

}  // namespace rods
