// Floors on how often the run records, for changes that arrive over the protocol (issue 14
// item 5): any loopback client may `set`, and setting the sampling, snapshot and field
// intervals to dt raised the HDF5 record from 181 KiB/s to 43 MB/s and made the run 10x slower.
// The config file, written by whoever starts rodd, is not bound by them.
//
// The floors are in steps, since the cost of recording is per step: at most one observables
// sample per 100 steps, one rod snapshot and one field record per 1000 steps (defaults: 500,
// 5000 and 5000 steps at dt = 2e-4). A `dt` change is held to them too.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "rods/params.hpp"

namespace rods::server {

inline constexpr double kMinSampleSteps = 100.0;
inline constexpr double kMinRecordSteps = 1000.0;  // snapshots and fields; 0 (off) is allowed

// When changing `name` leads to `next` recording more often than the floors allow: which
// interval, its value and its floor, as a message. nullopt when the change is within them
// (or does not touch the cadences).
std::optional<std::string> record_cadence_violation(const Params& next, std::string_view name);

}  // namespace rods::server
