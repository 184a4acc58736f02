// The store's row order (MODEL.md §1, §6): every spatial_sort_interval steps the rows are sorted
// by position — slabs of unit height in z, then x, then id — so that a contiguous range of rows
// is a band of the channel. The step's loops give each thread contiguous ranges of rows; in id
// order (birth order) a rod's neighbours were scattered over every range, and each thread read
// about half of them from cache lines the other core had just written. Sorted, a thread's
// neighbours are mostly its own: only the band edges (near z = 0, where the expansion flow
// v_z = a z is slowest) and the daughters appended since the last sort are shared.
//
// The order is part of the state: it is a function of the state at a step that is a multiple of
// the interval (never of the thread count), checkpoints store the rows as they are, and sums run
// in row order, so the trajectory stays the same for any thread count and across restart. With
// the interval 0 from the start the rows stay in id order (appended daughters have the largest
// ids), the engine's behaviour before the sort; set to 0 during a run, they keep their order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rods/rod_store.hpp"

namespace rods {

// The rows of `rods` in spatial order: by floor(z) (slabs of height d), then x, then id (ties
// of position cannot occur twice, ids are unique, so the order is total).
std::vector<std::size_t> spatial_order(const RodStore& rods);

// The rows of `rods` by ascending id: what the HDF5 record, the live view and every reader of
// "rods by id" see, whatever the store's order. The identity when the store is in id order.
// The second form reuses `rows`' memory.
std::vector<std::size_t> rows_by_id(const RodStore& rods);
void rows_by_id(const RodStore& rods, std::vector<std::size_t>& rows);

// True when order[k] == k for every k.
bool is_identity(const std::vector<std::size_t>& order);

}  // namespace rods
