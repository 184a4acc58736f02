#include "rods/rod_store.hpp"

namespace rods {

void RodStore::push_back(const Rod& r) {
  const std::size_t i = size();
  resize(i + 1);
  set(i, r);
}

Rod RodStore::get(std::size_t i) const {
  Rod r;
  r.id = id[i]; r.parent_id = parent_id[i];
  r.x = x[i]; r.z = z[i]; r.theta = theta[i];
  r.vx = vx[i]; r.vz = vz[i]; r.omega = omega[i];
  r.length = length[i]; r.growth_rate = growth_rate[i];
  r.division_length = division_length[i]; r.birth_time = birth_time[i];
  r.fx = fx[i]; r.fz = fz[i]; r.torque = torque[i];
  return r;
}

void RodStore::set(std::size_t i, const Rod& r) {
  id[i] = r.id; parent_id[i] = r.parent_id;
  x[i] = r.x; z[i] = r.z; theta[i] = r.theta;
  vx[i] = r.vx; vz[i] = r.vz; omega[i] = r.omega;
  length[i] = r.length; growth_rate[i] = r.growth_rate;
  division_length[i] = r.division_length; birth_time[i] = r.birth_time;
  fx[i] = r.fx; fz[i] = r.fz; torque[i] = r.torque;
}

}  // namespace rods
