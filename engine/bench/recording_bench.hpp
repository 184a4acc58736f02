// rods-bench's recording section: what the HDF5 recorder costs at the default cadences.
#pragma once

#include <cstdint>

#include "rods/world.hpp"

// Steps `world` (a steady state) `steps` more steps on one thread with a Recorder attached, writing to a
// temporary directory, and prints the recorder's share of the step time, what one sample,
// snapshot and block cost, and a durable flush (as before each checkpoint). The World goes on.
void report_recording_cost(rods::World& world, std::int64_t steps);
