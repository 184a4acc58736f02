// The layout of a recorder segment (rods/recorder.hpp, engine/RECORDING.md): what is recorded,
// with each dataset's name, unit, shape after (T, N) and description, and the fill values and
// chunk sizes. recorder_file.cpp creates the file from these tables; recorder.cpp buffers rows
// into them.
#pragma once

#include <hdf5.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "rods/world.hpp"

namespace rods::recorder_detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr std::int64_t kNoId = -1;
inline constexpr std::int64_t kNoStep = -1;
inline constexpr std::size_t kJournalBytes = 1024;   // per command, NUL included
inline constexpr hsize_t kSampleChunk = 1024;        // rows per chunk of a scalar series
inline constexpr hsize_t kLineageChunk = 4096;

struct ScalarObservable {
  const char* name;
  const char* unit;
  const char* description;
  double (*get)(const World&);
};

struct CountObservable {
  const char* name;
  const char* description;
  std::int64_t (*get)(const World&);
};

// MODEL.md §8, every sample. The counts come first: n_rods owns the shared step and time.
inline const std::array<CountObservable, 4> kCounts = {{
    {"n_rods", "number of rods N", [](const World& w) { return w.observables().n_rods; }},
    {"exits_low", "rods that left through z = -Lz/2 since t = 0", [](const World& w) { return w.observables().exits_low; }},
    {"exits_high", "rods that left through z = +Lz/2 since t = 0", [](const World& w) { return w.observables().exits_high; }},
    {"divisions", "divisions since t = 0", [](const World& w) { return w.observables().divisions; }},
}};

inline const std::array<ScalarObservable, 26> kScalars = {{
    {"mu", "1/time", "Stokes drag per unit mass in force at the sample", [](const World& w) { return w.observables().mu; }},
    {"mean_length", "d", "mean rod length", [](const World& w) { return w.observables().mean_length; }},
    {"packing_fraction", "1", "capsule area / (Lx Lz)", [](const World& w) { return w.observables().packing_fraction; }},
    {"Q", "1", "nematic order [<cos 2phi>^2 + <sin 2phi>^2]^(1/2), phi the angle to z", [](const World& w) { return w.observables().Q; }},
    {"director_angle", "rad", "director angle from the z axis, in (-pi/2, pi/2]", [](const World& w) { return w.observables().director_angle; }},
    {"nematic_xx", "1", "<u_x u_x - 1/2> (<u_z u_z - 1/2> = -nematic_xx)", [](const World& w) { return w.observables().nematic_xx; }},
    {"nematic_xz", "1", "<u_x u_z>", [](const World& w) { return w.observables().nematic_xz; }},
    {"sigma_paper_xx", "mass/time^2", "channel virial stress of rod-rod contacts, (1/(2V)) sum r_x F_x", [](const World& w) { return w.observables().sigma_paper.xx; }},
    {"sigma_paper_zz", "mass/time^2", "channel virial stress, (1/(2V)) sum r_z F_z", [](const World& w) { return w.observables().sigma_paper.zz; }},
    {"sigma_paper_xz", "mass/time^2", "channel virial stress, (1/(2V)) sum r_x F_z", [](const World& w) { return w.observables().sigma_paper.xz; }},
    {"sigma_paper_zx", "mass/time^2", "channel virial stress, (1/(2V)) sum r_z F_x", [](const World& w) { return w.observables().sigma_paper.zx; }},
    {"sigma_love_xx", "mass/time^2", "Love-Weber stress = 2 sigma_paper_xx", [](const World& w) { return w.observables().sigma_love.xx; }},
    {"sigma_love_zz", "mass/time^2", "Love-Weber stress = 2 sigma_paper_zz", [](const World& w) { return w.observables().sigma_love.zz; }},
    {"sigma_love_xz", "mass/time^2", "Love-Weber stress = 2 sigma_paper_xz", [](const World& w) { return w.observables().sigma_love.xz; }},
    {"sigma_love_zx", "mass/time^2", "Love-Weber stress = 2 sigma_paper_zx", [](const World& w) { return w.observables().sigma_love.zx; }},
    {"pressure_x", "mass/time^2", "P_x = -sigma_paper_xx", [](const World& w) { return w.observables().pressure_x; }},
    {"pressure_z", "mass/time^2", "P_z = -sigma_paper_zz", [](const World& w) { return w.observables().pressure_z; }},
    {"wall_force_low", "mass d/time^2", "x-force of the rods on the wall at x = -Lx/2 (<= 0)", [](const World& w) { return w.observables().wall_force_low; }},
    {"wall_force_high", "mass d/time^2", "x-force of the rods on the wall at x = +Lx/2 (>= 0)", [](const World& w) { return w.observables().wall_force_high; }},
    {"max_overlap", "d", "largest rod-rod or rod-wall overlap in the sampled step", [](const World& w) { return w.observables().max_overlap; }},
    {"n_columns", "1", "column count N_c: median over lines z = const of the rods crossing them", [](const World& w) { return w.observables().n_columns; }},
    {"n_columns_q1", "1", "first quartile of the column count over lines", [](const World& w) { return w.observables().n_columns_q1; }},
    {"n_columns_q3", "1", "third quartile of the column count over lines", [](const World& w) { return w.observables().n_columns_q3; }},
    {"crossing_contacts", "1", "pathological contacts with crossing axes since t = 0 (rod-steps)",
     [](const World& w) { return static_cast<double>(w.state().crossing_contacts); }},
    {"time_step", "time", "integration time step dt in force", [](const World& w) { return w.params().dt; }},
    {"sample_interval", "time", "sampling interval in force", [](const World& w) { return w.params().sample_interval; }},
}};

// Per-rod columns of a snapshot with double values: name, unit, values per rod, description.
struct RodColumn {
  const char* name;
  const char* unit;
  std::vector<hsize_t> rest;   // dimensions after (T, N)
  const char* description;
};
inline const std::array<RodColumn, 9> kRodColumns = {{
    {"position", "d", {2}, "centre (x, z)"},
    {"orientation", "1", {2}, "unit axis u = (cos theta, sin theta) in (x, z), theta from +x towards +z"},
    {"velocity", "d/time", {2}, "centre velocity (v_x, v_z)"},
    {"length", "d", {}, "rod length l (tip to tip when length_includes_caps)"},
    {"angular_velocity", "rad/time", {}, "angular velocity omega"},
    {"growth_rate", "1/time", {}, "own growth rate a_g"},
    {"division_length", "d", {}, "own division length l_m"},
    {"birth_time", "time", {}, "time of birth (0 for the initial rods)"},
    {"virial", "mass d^2/time^2", {2, 2},
     "per-rod stress: virial W[a][b] = sum over contacts of r_a F_b, a, b in (x, z); the paper "
     "stress of a region V is sum W / (2 V) (Love-Weber: twice that)"},
}};
inline std::size_t components(const RodColumn& c) {
  std::size_t n = 1;
  for (hsize_t d : c.rest) n *= d;
  return n;
}

}  // namespace rods::recorder_detail
