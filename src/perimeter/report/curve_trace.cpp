// SPDX-License-Identifier: MIT
#include "perimeter/report/curve_trace.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/curve/curve_sampling.hpp"

namespace perimeter::report {

namespace {

// Marching squares and Newton projection are curve::sample_gamma's (one
// implementation for the analysis tools, the generators and the figures).
std::vector<CurvePolyline> trace_once(const curve::Curve& curve, const TraceBox& box, const TraceParams& params) {
  if (!(std::isfinite(box.x0) && std::isfinite(box.x1) && std::isfinite(box.y0) && std::isfinite(box.y1)) ||
      !(box.x0 < box.x1) || !(box.y0 < box.y1)) {
    throw InputError("curve trace: the box must be finite and not empty");
  }
  curve::GammaSamplingParams p;
  p.box = curve::SamplingBox{box.x0, box.x1, box.y0, box.y1};
  p.cells = std::clamp(params.cells, 4, 20000);
  p.newton_iterations = std::max(params.newton_iterations, 40);
  std::vector<CurvePolyline> out;
  for (auto& loop : curve::sample_gamma(curve, p)) {
    if (loop.points.size() >= 2) out.push_back(CurvePolyline{std::move(loop.points), loop.closed});
  }
  return out;
}

}  // namespace

std::vector<CurvePolyline> trace_curve(const curve::Curve& curve, const TraceBox& box, const TraceParams& params) {
  std::vector<CurvePolyline> coarse = trace_once(curve, box, params);
  // A piece much smaller than the box (a large team spread far around a
  // small curve) is traced again on its own box, grown by two coarse cells,
  // so that it gets the full resolution.
  const int cells = std::max(4, params.cells);
  const double cell = std::max(box.x1 - box.x0, box.y1 - box.y0) / cells;
  std::vector<CurvePolyline> out;
  for (auto& piece : coarse) {
    double x0 = piece.points[0].x(), x1 = x0, y0 = piece.points[0].y(), y1 = y0;
    for (const Vec3& q : piece.points) {
      x0 = std::min(x0, q.x());
      x1 = std::max(x1, q.x());
      y0 = std::min(y0, q.y());
      y1 = std::max(y1, q.y());
    }
    const TraceBox sub{std::max(box.x0, x0 - 2 * cell), std::min(box.x1, x1 + 2 * cell),
                       std::max(box.y0, y0 - 2 * cell), std::min(box.y1, y1 + 2 * cell)};
    const bool small = (sub.x1 - sub.x0) < 0.25 * (box.x1 - box.x0) && (sub.y1 - sub.y0) < 0.25 * (box.y1 - box.y0);
    if (!small) {
      out.push_back(std::move(piece));
      continue;
    }
    for (auto& fine : trace_once(curve, sub, params)) out.push_back(std::move(fine));
  }
  return out;
}

void write_curve_csv(const std::filesystem::path& path, const std::vector<CurvePolyline>& pieces) {
  const std::filesystem::path tmp = path.string() + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(path.string() + ": cannot write");
  std::fputs("component,x,y,z\n", f);
  std::string line;
  for (std::size_t c = 0; c < pieces.size(); ++c) {
    const auto& pts = pieces[c].points;
    const std::size_t n = pts.size() + (pieces[c].closed ? 1 : 0);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3& q = pts[k % pts.size()];
      line = std::to_string(c);
      for (const double v : {q.x(), q.y(), q.z()}) {
        line += ',';
        format::append_general(line, v, 17);
      }
      line += '\n';
      std::fputs(line.c_str(), f);
    }
  }
  const bool ok = std::fclose(f) == 0;
  std::error_code ec;
  if (ok) std::filesystem::rename(tmp, path, ec);
  if (!ok || ec) throw InputError(path.string() + ": cannot write");
}

}  // namespace perimeter::report
