// Whether the time step resolves the contacts it will integrate (MODEL.md §6): an estimate of
// the steps per Hertz contact, and a warning to log when there are too few.
//
// Why: the engine does not choose dt. The default 2×10⁻⁴ gives ≥ 40 steps per contact at the
// default stiffness and a = 1 (MODEL.md §6, and the dt-convergence test), but the contact time
// shrinks with a stiffer law and, with `contact_scales_with_growth`, as 1/a — a run at a = 4 or
// with k_n ten times larger keeps the default dt and ends, some time later, at the overlap bound
// with a message about an overlap, not about dt. The daemon logs this advice when a run starts
// and whenever a change makes it apply, so the cause is named before it shows.
#pragma once

#include <string>

#include "rods/params.hpp"

namespace rods {

// Estimated steps of dt per rod–rod contact. The Hertz contact time is t_c ∝ (m/k)^{2/5} v^{−1/5}
// (impact speed v); with the engine's masses fixed by the rods, it is scaled here from the
// default's ≥ 40 steps: t_c = 40 × 2×10⁻⁴ × (2×10⁶ / k)^{2/5} × (1/a)^{1/5}, where k is the
// stiffest elastic law in force (k_n, or k_c with a core) as the engine applies it (× a² under
// contact_scales_with_growth) and the speeds scale with a. Overdamped runs have another
// criterion (MODEL.md §6) and get no estimate (+∞).
double steps_per_contact(const Params& p);

// Fewer steps per contact than this are worth a warning: half the default's resolution.
inline constexpr double kAdvisedStepsPerContact = 20.0;

// Empty when dt resolves the contacts with at least kAdvisedStepsPerContact steps; otherwise a
// sentence naming dt, the estimate, the parameters behind it and the dt to take.
std::string time_step_advice(const Params& p);

}  // namespace rods
