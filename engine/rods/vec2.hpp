// A 2-vector in the (x, z) plane with the arithmetic spelled out, so the order of every floating
// point operation is explicit (the determinism contract; no library reorders it).
#pragma once

#include <cmath>

namespace rods {

struct Vec2 {
  double x = 0.0;
  double z = 0.0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.z + b.z}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.z - b.z}; }
inline Vec2 operator-(Vec2 a) { return {-a.x, -a.z}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.z}; }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.z * b.z; }
// 2-D cross product a×b = a_x b_z − a_z b_x (MODEL.md §1).
inline double cross(Vec2 a, Vec2 b) { return a.x * b.z - a.z * b.x; }
// ω×r = ω(−r_z, r_x) for an angular velocity ω about the axis normal to the plane.
inline Vec2 cross(double omega, Vec2 r) { return {-omega * r.z, omega * r.x}; }
inline double norm2(Vec2 a) { return dot(a, a); }

}  // namespace rods
