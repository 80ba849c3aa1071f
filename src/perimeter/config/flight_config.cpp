// SPDX-License-Identifier: MIT
#include "perimeter/config/flight_config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter::config {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw InputError("flight." + field + ": " + what);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

// Distance from (px, py) to the segment (ax, ay)-(bx, by) in the plane.
double seg2(double px, double py, double ax, double ay, double bx, double by) noexcept {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  double s = len2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return std::hypot(px - (ax + s * dx), py - (ay + s * dy));
}

// Do segments p1p2 and p3p4 properly cross (or touch)?
bool segments_cross(std::pair<double, double> p1, std::pair<double, double> p2, std::pair<double, double> p3,
                    std::pair<double, double> p4) noexcept {
  auto orient = [](auto a, auto b, auto c) {
    const double v = (b.first - a.first) * (c.second - a.second) - (b.second - a.second) * (c.first - a.first);
    return (v > 0) - (v < 0);
  };
  const int o1 = orient(p1, p2, p3), o2 = orient(p1, p2, p4), o3 = orient(p3, p4, p1), o4 = orient(p3, p4, p2);
  return o1 != o2 && o3 != o4 && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0;
}

}  // namespace

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) noexcept {
  const Vec3 d = b - a;
  const double len2 = d.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * d)).norm();
}

double Geofence::horizontal_depth(double x, double y) const noexcept {
  // Even-odd crossing test for the sign, nearest edge for the magnitude.
  bool inside = false;
  double dmin = 1e300;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const auto [xi, yi] = polygon[i];
    const auto [xj, yj] = polygon[j];
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) inside = !inside;
    dmin = std::min(dmin, seg2(x, y, xi, yi, xj, yj));
  }
  return inside ? dmin : -dmin;
}

double Geofence::depth(const Vec3& q) const noexcept {
  return std::min({horizontal_depth(q.x(), q.y()), q.z() - floor, ceiling - q.z()});
}

bool Geofence::allows(const Vec3& q, bool check_floor) const noexcept {
  if (!q.allFinite()) return false;
  const double h = std::min(horizontal_depth(q.x(), q.y()), ceiling - q.z());
  return h >= margin && (!check_floor || q.z() - floor >= margin);
}

std::string Geofence::violated_face(const Vec3& q, bool check_floor) const {
  if (!q.allFinite()) return "position not finite";
  if (ceiling - q.z() < margin) return "ceiling (z > " + num(ceiling - margin) + " m)";
  if (check_floor && q.z() - floor < margin) return "floor (z < " + num(floor + margin) + " m)";
  if (horizontal_depth(q.x(), q.y()) < margin) return "side (less than " + num(margin) + " m inside the polygon)";
  return "";
}

Vec3 FlightConfig::pad(const std::vector<RobotSpec>& robots, std::size_t i) const {
  if (pads.empty()) return {robots[i].position.x(), robots[i].position.y(), ground};
  return {pads[i].first, pads[i].second, ground};
}

Vec3 FlightConfig::hover_point(const std::vector<RobotSpec>& robots, std::size_t i) const {
  Vec3 p = pad(robots, i);
  p.z() += takeoff_height;
  return p;
}

void FlightConfig::validate(std::size_t robots) const {
  auto positive = [](const char* field, double v, const char* unit) {
    if (!(std::isfinite(v) && v > 0)) fail(field, std::string("expected a finite number > 0 [") + unit + "], got " + num(v));
  };
  if (!std::isfinite(ground)) fail("ground", "expected a finite height [m]");
  positive("takeoff_height", takeoff_height, "m");
  positive("takeoff_speed", takeoff_speed, "m/s");
  positive("land_speed", land_speed, "m/s");
  positive("goto_speed", goto_speed, "m/s");
  positive("arrive_tolerance", arrive_tolerance, "m");
  if (!(std::isfinite(clearance) && clearance >= 0)) fail("clearance", "expected a finite gap >= 0 [m], got " + num(clearance));
  if (!pads.empty() && pads.size() != robots) {
    fail("pads", "expected one pad per robot (" + std::to_string(robots) + "), got " + std::to_string(pads.size()));
  }
  for (const auto& [x, y] : pads) {
    if (!std::isfinite(x) || !std::isfinite(y)) fail("pads", "expected finite [x, y] pairs [m]");
  }
  const FailsafeConfig& f = failsafe;
  positive("failsafe.pose_timeout", f.pose_timeout, "s");
  positive("failsafe.neighbour_timeout", f.neighbour_timeout, "s");
  if (!(std::isfinite(f.operator_timeout) && f.operator_timeout >= 0)) {
    fail("failsafe.operator_timeout", "expected a finite time >= 0 [s] (0: no heartbeat required), got " + num(f.operator_timeout));
  }
  if (!(std::isfinite(f.hover_time) && f.hover_time >= 0)) fail("failsafe.hover_time", "expected a finite time >= 0 [s]");
  if (!(std::isfinite(f.stop_hover_time) && f.stop_hover_time >= 0)) {
    fail("failsafe.stop_hover_time", "expected a finite time >= 0 [s]");
  }
  positive("failsafe.future_stamp", f.future_stamp, "s");
  positive("failsafe.stale_stamp", f.stale_stamp, "s");
  if (geofence) {
    const Geofence& g = *geofence;
    if (g.polygon.size() < 3) fail("geofence.polygon", "expected at least 3 vertices [x, y]");
    for (const auto& [x, y] : g.polygon) {
      if (!std::isfinite(x) || !std::isfinite(y)) fail("geofence.polygon", "expected finite [x, y] pairs [m]");
    }
    const std::size_t n = g.polygon.size();
    double area2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& a = g.polygon[i];
      const auto& b = g.polygon[(i + 1) % n];
      area2 += a.first * b.second - b.first * a.second;
      for (std::size_t j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // neighbours through the closing edge
        if (segments_cross(a, b, g.polygon[j], g.polygon[(j + 1) % n])) {
          fail("geofence.polygon", "edges " + std::to_string(i) + " and " + std::to_string(j) +
                                       " cross: expected a simple polygon (vertices in order around it)");
        }
      }
    }
    if (!(std::abs(area2) > 1e-9)) fail("geofence.polygon", "the polygon has no area");
    if (!std::isfinite(g.floor) || !std::isfinite(g.ceiling) || !(g.floor < g.ceiling)) {
      fail("geofence.ceiling", "expected finite floor < ceiling [m], got floor " + num(g.floor) + ", ceiling " + num(g.ceiling));
    }
    if (!(std::isfinite(g.margin) && g.margin >= 0)) fail("geofence.margin", "expected a finite distance >= 0 [m]");
    if (!(std::isfinite(g.lookahead) && g.lookahead >= 0)) fail("geofence.lookahead", "expected a finite time >= 0 [s]");
  }
}

std::string FlightConfig::plan_problem(const std::vector<RobotSpec>& robots) const {
  const std::size_t n = robots.size();
  auto id = [&](std::size_t i) { return "robot " + std::to_string(robots[i].id); };
  auto gap = [&](std::size_t i, std::size_t j) {
    return robots[i].params.radius + robots[j].params.radius + clearance;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 pi = pad(robots, i);
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec3 pj = pad(robots, j);
      const double d = std::hypot(pi.x() - pj.x(), pi.y() - pj.y());
      if (d < gap(i, j)) {
        return "flight.pads: the pads of " + id(i) + " and " + id(j) + " are " + num(d) + " m apart; takeoff needs r_i + r_j + clearance = " +
               num(gap(i, j)) + " m";
      }
    }
    if (geofence) {
      if (!geofence->allows(robots[i].position)) {
        return "flight.geofence: " + id(i) + "'s start is outside the fence (" + geofence->violated_face(robots[i].position) +
               ", margin " + num(geofence->margin) + " m)";
      }
      if (!geofence->allows(hover_point(robots, i), false)) {
        return "flight.geofence: " + id(i) + "'s hover point after takeoff is outside the fence (" +
               geofence->violated_face(hover_point(robots, i), false) + ")";
      }
    }
  }
  // Sequential transit: robot k moves while j < k stand at their starts
  // and j > k hover over their pads.
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 a = hover_point(robots, k), b = robots[k].position;
    if (geofence) {
      for (int s = 0; s <= 64; ++s) {
        const Vec3 p = a + (b - a) * (s / 64.0);
        if (!geofence->allows(p)) {
          return "flight.geofence: " + id(k) + "'s transit from its hover point to its start leaves the fence (" +
                 geofence->violated_face(p) + ")";
        }
      }
    }
    for (std::size_t j = 0; j < n; ++j) {
      if (j == k) continue;
      const Vec3 p = j < k ? robots[j].position : hover_point(robots, j);
      const double d = segment_distance(p, a, b);
      if (d < gap(k, j)) {
        return "flight: " + id(k) + "'s transit to its start passes " + num(d) + " m from " + id(j) + " (" +
               (j < k ? "at its start" : "over its pad") + "); one at a time needs r_k + r_j + clearance = " + num(gap(k, j)) +
               " m (move the pads or the starts)";
      }
    }
  }
  return "";
}

}  // namespace perimeter::config
