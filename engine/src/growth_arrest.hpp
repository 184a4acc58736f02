// Growth arrest under compression (MODEL.md §2, issue 10's hypothesis 6): a rod pressed so hard
// that its deepest overlap δ reaches growth_arrest_overlap stops growing, and grows at
// a_g max(0, 1 − δ/growth_arrest_overlap) below that. It lets soft contacts fill the channel
// without the start-up overlaps that stop the run, and is the simplest form of the pressure
// inhibition of growth that real cells show.
#pragma once

#include <vector>

#include "kick_drift_grow.hpp"
#include "neighbour_list.hpp"
#include "rods/contact_law.hpp"
#include "rods/params.hpp"
#include "rods/rod_store.hpp"

namespace rods {

// Each rod's deepest overlap (n) with any listed rod or a side wall, 0 when it touches nothing,
// from the hot copy `bodies` (n, at the positions the overlaps are wanted for).
std::vector<double> deepest_overlaps(const Params& params, const std::vector<ContactBody>& bodies,
                                     const NeighbourList& neighbours);

// The step's growth factors, before its drift. With growth_arrest_overlap > 0: growth.arrest (n)
// = max(0, 1 − δ/growth_arrest_overlap) for the overlaps δ at the step's starting positions and
// growth.factor = e^{a_g arrest dt}, both for this step only. The overlaps are a function of the
// state alone, so a run restarted from a checkpoint arrests exactly the same rods. With the switch
// off: the plain factors e^{a_g dt} (GrowthFactors::refresh, cached between steps), after undoing
// an earlier arrest. `scratch` is overwritten.
void step_growth_factors(const Params& params, const RodStore& rods,
                         const NeighbourList& neighbours, std::vector<ContactBody>& scratch,
                         GrowthFactors& growth);

}  // namespace rods
