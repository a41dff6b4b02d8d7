// Plain 2-D vector in the horizontal ocean plane (metres or metres per second).
#pragma once

#include <cmath>

namespace auvtrack {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
constexpr Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
constexpr Vec2& operator+=(Vec2& a, Vec2 b) {
  a.x += b.x;
  a.y += b.y;
  return a;
}
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
constexpr double norm_squared(Vec2 a) { return dot(a, a); }
inline double norm(Vec2 a) { return std::sqrt(norm_squared(a)); }
// a / |a|, or `fallback` when a is (numerically) zero.
inline Vec2 normalized_or(Vec2 a, Vec2 fallback) {
  const double n = norm(a);
  return n > 1e-12 ? (1.0 / n) * a : fallback;
}

// Rotates `a` by the angle whose cosine and sine are given (counter-clockwise).
constexpr Vec2 rotate(Vec2 a, double cos_angle, double sin_angle) {
  return {cos_angle * a.x - sin_angle * a.y, sin_angle * a.x + cos_angle * a.y};
}

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace auvtrack
