// Phase 3a of the step: every listed pair's rod–rod contact (MODEL.md §3), evaluated once from
// its lower-id rod so the pair force is bitwise antisymmetric. The pair filter (pair_filter.hpp)
// drops candidates that cannot touch before the exact closest points, which the candidate kernel
// (candidate_kernel.hpp) computes several pairs at a time when SIMD is on (rods/simd.hpp); both
// leave every contact's bits as the scalar contact law gives them. Under the sphere_chain rule
// (rods/sphere_chain.hpp) the same filter and closest points decide which pairs touch, and the
// chain itself is evaluated by scalar code.
#pragma once

#include <cstdint>
#include <vector>

#include "contact_laws.hpp"
#include "neighbour_list.hpp"
#include "rods/contact_law.hpp"
#include "rods/sphere_chain.hpp"

namespace rods {

struct PairStats {
  double max_overlap = 0.0;     // largest rod–rod δ (sphere_chain: deepest sub-contact) [d]
  std::int64_t crossings = 0;   // contacts with crossing axes
  std::int64_t candidates = 0;  // listed pairs examined
  std::int64_t contacts = 0;    // of those, touching
};

// Reads the hot copy `bodies` (n) and the lists; writes `contacts` (pair_count, indexed by
// NeighbourList::pair_index) and, under sphere_chain, `moments` (pair_count, the same index; read
// only where the contact touches); under closest_points `moments` is left empty.
PairStats evaluate_pair_contacts(const std::vector<ContactBody>& bodies, NeighbourList& neighbours,
                                 const ContactLaws& laws, int threads,
                                 std::vector<RodContact>& contacts,
                                 std::vector<ContactMoment>& moments);

}  // namespace rods
