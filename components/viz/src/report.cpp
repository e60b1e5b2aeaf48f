#include "gust/viz/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace gust::viz {

namespace {

std::string esc(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fmt(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}
// SVG coordinates: one decimal is enough on screen.
std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", std::isfinite(v) ? v : 0.0);
  return buf;
}

std::string force_label(const std::optional<Eigen::Vector3d>& f) {
  if (!f) return "scenario";
  char buf[96];
  std::snprintf(buf, sizeof(buf), "(%g, %g, %g)", f->x(), f->y(), f->z());
  return buf;
}

// Tick values covering [lo, hi] with a 1-2-5 step, about n of them.
std::vector<double> nice_ticks(double lo, double hi, int n) {
  std::vector<double> t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return t;
  const double raw = (hi - lo) / std::max(1, n);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

// A data -> pixel mapping with a frame, ticks and labels.
struct Axes {
  double x0, x1, y0, y1;    // data range
  double left, top, w, h;   // plot area, px
  double X(double x) const { return left + (x - x0) / (x1 - x0) * w; }
  double Y(double y) const { return top + h - (y - y0) / (y1 - y0) * h; }

  std::string frame(const std::string& xlabel, const std::string& ylabel, bool x_ticks = true) const {
    std::ostringstream s;
    s << "<rect class=\"frame\" x=\"" << px(left) << "\" y=\"" << px(top) << "\" width=\"" << px(w) << "\" height=\""
      << px(h) << "\" fill=\"none\" stroke=\"#444\"/>";
    if (x_ticks)
      for (const double t : nice_ticks(x0, x1, 6))
        s << "<line x1=\"" << px(X(t)) << "\" y1=\"" << px(top + h) << "\" x2=\"" << px(X(t)) << "\" y2=\""
          << px(top + h + 4) << "\" stroke=\"#444\"/><text x=\"" << px(X(t)) << "\" y=\"" << px(top + h + 16)
          << "\" text-anchor=\"middle\">" << fmt(t, t == std::round(t) ? 0 : 1) << "</text>";
    for (const double t : nice_ticks(y0, y1, 5))
      s << "<line x1=\"" << px(left - 4) << "\" y1=\"" << px(Y(t)) << "\" x2=\"" << px(left) << "\" y2=\"" << px(Y(t))
        << "\" stroke=\"#444\"/><line x1=\"" << px(left) << "\" y1=\"" << px(Y(t)) << "\" x2=\"" << px(left + w)
        << "\" y2=\"" << px(Y(t)) << "\" stroke=\"#eee\"/><text x=\"" << px(left - 6) << "\" y=\"" << px(Y(t) + 4)
        << "\" text-anchor=\"end\">" << fmt(t, std::abs(t - std::round(t)) < 1e-9 ? 0 : (std::abs(t * 10 - std::round(t * 10)) < 1e-6 ? 1 : 2)) << "</text>";
    s << "<text x=\"" << px(left + w / 2) << "\" y=\"" << px(top + h + 32) << "\" text-anchor=\"middle\">" << esc(xlabel)
      << "</text><text transform=\"translate(" << px(left - 38) << "," << px(top + h / 2)
      << ") rotate(-90)\" text-anchor=\"middle\">" << esc(ylabel) << "</text>";
    return s.str();
  }
};

const char* kMethodColours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02"};

// Diverging map for a_y in [-lim, lim]: blue (-), grey (0), red (+).
std::string diverging(double v, double lim) {
  const double t = std::clamp(v / lim, -1.0, 1.0);
  const double g[3] = {190, 190, 190}, neg[3] = {33, 102, 172}, pos[3] = {178, 24, 43};
  const double* end = t < 0 ? neg : pos;
  const double a = std::abs(t);
  char buf[16];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", static_cast<int>(g[0] + a * (end[0] - g[0])),
                static_cast<int>(g[1] + a * (end[1] - g[1])), static_cast<int>(g[2] + a * (end[2] - g[2])));
  return buf;
}

std::string table(const std::vector<ReportRow>& rows) {
  std::ostringstream s;
  s << "<table id=\"results\"><thead><tr><th>scenario</th><th>method</th><th>force m/s&sup2;</th><th>trials</th>"
       "<th>success</th><th>time s</th><th>cost m&sup2;/s&sup3;</th><th>min clearance m</th><th>replans</th>"
       "<th>NMPC ms (median)</th></tr></thead><tbody>";
  for (const auto& r : rows)
    s << "<tr><td>" << esc(r.scenario) << "</td><td>" << esc(r.method) << "</td><td>" << force_label(r.force)
      << "</td><td>" << r.trials << "</td><td>" << fmt(100.0 * r.success_rate, 0) << "%</td><td>" << fmt(r.traj_time_s)
      << "</td><td>" << fmt(r.control_cost) << "</td><td>" << fmt(r.min_clearance_m, 3) << "</td><td>"
      << fmt(r.replans_mean) << "</td><td>" << fmt(r.nmpc_ms_median, 3) << "</td></tr>";
  s << "</tbody></table>";
  return s.str();
}

std::vector<std::string> methods_of(const std::vector<ReportRow>& rows, const std::vector<ReportTrace>& traces) {
  std::vector<std::string> m;
  const auto add = [&](const std::string& name) {
    if (std::find(m.begin(), m.end(), name) == m.end()) m.push_back(name);
  };
  for (const auto& r : rows) add(r.method);
  for (const auto& t : traces) add(t.method);
  return m;
}

std::string legend(const std::vector<std::string>& methods, double x, double y) {
  std::ostringstream s;
  for (size_t i = 0; i < methods.size(); ++i)
    s << "<line x1=\"" << px(x) << "\" y1=\"" << px(y + 16.0 * i) << "\" x2=\"" << px(x + 18) << "\" y2=\""
      << px(y + 16.0 * i) << "\" stroke=\"" << kMethodColours[i % 6] << "\" stroke-width=\"2.5\"/><text x=\""
      << px(x + 24) << "\" y=\"" << px(y + 16.0 * i + 4) << "\">" << esc(methods[i]) << "</text>";
  return s.str();
}

// Figure 1: x = forces sorted by magnitude (categorical), y = success rate.
std::string success_figure(const std::vector<ReportRow>& rows) {
  std::vector<std::optional<Eigen::Vector3d>> forces;
  for (const auto& r : rows) {
    const bool seen = std::any_of(forces.begin(), forces.end(), [&](const auto& f) {
      return f.has_value() == r.force.has_value() && (!f || f->isApprox(*r.force, 1e-12) || *f == *r.force);
    });
    if (!seen) forces.push_back(r.force);
  }
  std::stable_sort(forces.begin(), forces.end(), [](const auto& a, const auto& b) {
    return (a ? a->norm() : -1.0) < (b ? b->norm() : -1.0);
  });
  const auto index_of = [&](const std::optional<Eigen::Vector3d>& f) {
    for (size_t i = 0; i < forces.size(); ++i)
      if (forces[i].has_value() == f.has_value() && (!f || *forces[i] == *f)) return static_cast<double>(i);
    return 0.0;
  };
  const std::vector<std::string> methods = methods_of(rows, {});
  const double W = 640, H = 320;
  const Axes ax{-0.5, std::max<double>(0.5, static_cast<double>(forces.size()) - 0.5), 0.0, 1.0, 60, 20, 400, 240};
  std::ostringstream s;
  s << "<svg class=\"figure\" id=\"success-vs-force\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W
    << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H << "\">";
  s << ax.frame("zone force (m/s\xc2\xb2), by magnitude", "success rate", false);
  for (size_t i = 0; i < forces.size(); ++i)
    s << "<text x=\"" << px(ax.X(static_cast<double>(i))) << "\" y=\"" << px(ax.top + ax.h + 16)
      << "\" text-anchor=\"middle\">" << force_label(forces[i]) << "</text>";
  for (size_t m = 0; m < methods.size(); ++m) {
    std::vector<std::pair<double, double>> pts;
    for (const auto& r : rows)
      if (r.method == methods[m]) pts.emplace_back(index_of(r.force), r.success_rate);
    std::sort(pts.begin(), pts.end());
    const char* colour = kMethodColours[m % 6];
    s << "<polyline class=\"series\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
    for (const auto& [x, y] : pts) s << px(ax.X(x)) << "," << px(ax.Y(y)) << " ";
    s << "\"/>";
    for (const auto& [x, y] : pts)
      s << "<circle cx=\"" << px(ax.X(x)) << "\" cy=\"" << px(ax.Y(y)) << "\" r=\"4\" fill=\"" << colour << "\"/>";
  }
  s << legend(methods, ax.left + ax.w + 20, ax.top + 10) << "</svg>";
  return s.str();
}

// Figure 2: one top view per trace.
std::string trajectory_figure(const ReportTrace& trace, const ReportWorld& world, double ay_lim, int index) {
  Eigen::Vector2d lo = world.bounds_min.head<2>(), hi = world.bounds_max.head<2>();
  if (!((hi - lo).array() > 0).all()) {
    lo = Eigen::Vector2d::Constant(1e300);
    hi = Eigen::Vector2d::Constant(-1e300);
    for (const auto& p : trace.samples) {
      lo = lo.cwiseMin(p.position.head<2>());
      hi = hi.cwiseMax(p.position.head<2>());
    }
    if (!((hi - lo).array() > 0).all()) {
      lo = Eigen::Vector2d(-1, -1);
      hi = Eigen::Vector2d(1, 1);
    }
  }
  const double w = 460;
  const double h = std::clamp(w * (hi.y() - lo.y()) / (hi.x() - lo.x()), 80.0, 460.0);
  const Axes ax{lo.x(), hi.x(), lo.y(), hi.y(), 50, 28, w, h};
  const double W = ax.left + w + 20, H = ax.top + h + 42;
  std::ostringstream s;
  s << "<svg class=\"figure traj\" id=\"traj-" << index << "\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << px(W)
    << "\" height=\"" << px(H) << "\" viewBox=\"0 0 " << px(W) << " " << px(H) << "\">";
  s << "<text x=\"" << px(ax.left) << "\" y=\"16\" font-weight=\"bold\">" << esc(trace.method) << ", force "
    << force_label(trace.force) << ", seed " << trace.seed << ": " << (trace.success ? "success" : "FAIL")
    << (trace.end_reason.empty() ? "" : " (" + esc(trace.end_reason) + ")") << "</text>";
  s << "<clipPath id=\"clip-" << index << "\"><rect x=\"" << px(ax.left) << "\" y=\"" << px(ax.top) << "\" width=\""
    << px(w) << "\" height=\"" << px(h) << "\"/></clipPath><g clip-path=\"url(#clip-" << index << ")\">";
  for (const auto& z : world.zones) {
    s << "<rect class=\"zone\" x=\"" << px(ax.X(z.min.x())) << "\" y=\"" << px(ax.Y(z.max.y())) << "\" width=\""
      << px(ax.X(z.max.x()) - ax.X(z.min.x())) << "\" height=\"" << px(ax.Y(z.min.y()) - ax.Y(z.max.y()))
      << "\" fill=\"#9ecae1\" fill-opacity=\"0.25\" stroke=\"#6baed6\"/>";
    const Eigen::Vector2d f = trace.force ? trace.force->head<2>() : z.force.head<2>();
    if (f.norm() > 1e-9) {
      const Eigen::Vector2d c = 0.5 * (z.min + z.max).head<2>();
      const Eigen::Vector2d tip = c + f.normalized() * 0.3 * std::min(z.max.x() - z.min.x(), z.max.y() - z.min.y());
      s << "<line class=\"zone-force\" x1=\"" << px(ax.X(c.x())) << "\" y1=\"" << px(ax.Y(c.y())) << "\" x2=\""
        << px(ax.X(tip.x())) << "\" y2=\"" << px(ax.Y(tip.y())) << "\" stroke=\"#3182bd\" stroke-width=\"2\" "
        << "marker-end=\"url(#arrow)\"/>";
    }
  }
  for (const auto& b : world.boxes) {
    s << "<polygon class=\"obstacle\" fill=\"#777\" points=\"";
    const double c = std::cos(b.yaw), sn = std::sin(b.yaw);
    for (const auto& [u, v] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const double dx = u * b.half_extents.x(), dy = v * b.half_extents.y();
      s << px(ax.X(b.center.x() + c * dx - sn * dy)) << "," << px(ax.Y(b.center.y() + sn * dx + c * dy)) << " ";
    }
    s << "\"/>";
  }
  const double scale = w / (hi.x() - lo.x());
  for (const auto& cyl : world.cylinders)
    s << "<circle class=\"obstacle\" cx=\"" << px(ax.X(cyl.center.x())) << "\" cy=\"" << px(ax.Y(cyl.center.y()))
      << "\" r=\"" << px(cyl.radius * scale) << "\" fill=\"#777\"/>";
  // Trajectory: one segment per sample pair, coloured by a_y at the segment start.
  for (size_t i = 1; i < trace.samples.size(); ++i) {
    const auto& a = trace.samples[i - 1];
    const auto& b = trace.samples[i];
    s << "<line class=\"seg\" x1=\"" << px(ax.X(a.position.x())) << "\" y1=\"" << px(ax.Y(a.position.y()))
      << "\" x2=\"" << px(ax.X(b.position.x())) << "\" y2=\"" << px(ax.Y(b.position.y())) << "\" stroke=\""
      << diverging(a.a_cmd.y(), ay_lim) << "\" stroke-width=\"3\" stroke-linecap=\"round\"/>";
  }
  s << "<circle cx=\"" << px(ax.X(world.start.x())) << "\" cy=\"" << px(ax.Y(world.start.y()))
    << "\" r=\"5\" fill=\"none\" stroke=\"#000\"/>";
  for (const auto& g : world.goals)
    s << "<rect x=\"" << px(ax.X(g.x()) - 5) << "\" y=\"" << px(ax.Y(g.y()) - 5)
      << "\" width=\"10\" height=\"10\" fill=\"none\" stroke=\"#000\"/>";
  s << "</g>" << ax.frame("x (m)", "y (m)") << "</svg>";
  return s.str();
}

std::string colour_bar(double lim) {
  std::ostringstream s;
  s << "<svg class=\"colourbar\" xmlns=\"http://www.w3.org/2000/svg\" width=\"460\" height=\"44\" viewBox=\"0 0 460 44\">";
  for (int i = 0; i < 40; ++i) {
    const double v = -lim + (i + 0.5) * 2 * lim / 40;
    s << "<rect x=\"" << (50 + i * 9) << "\" y=\"4\" width=\"9\" height=\"14\" fill=\"" << diverging(v, lim) << "\"/>";
  }
  s << "<text x=\"50\" y=\"32\" text-anchor=\"middle\">" << fmt(-lim, 1) << "</text><text x=\"230\" y=\"32\" "
    << "text-anchor=\"middle\">0</text><text x=\"410\" y=\"32\" text-anchor=\"middle\">" << fmt(lim, 1)
    << "</text><text x=\"230\" y=\"43\" text-anchor=\"middle\" font-size=\"10\">commanded a_y (m/s\xc2\xb2)</text></svg>";
  return s.str();
}

// Figure 3: force components over time, true (solid) and estimated (dashed).
std::string force_figure(const ReportTrace& trace, int index) {
  double t0 = 0, t1 = 1, lo = -0.5, hi = 0.5;
  if (!trace.samples.empty()) {
    t0 = trace.samples.front().t_s;
    t1 = std::max(t0 + 1e-3, trace.samples.back().t_s);
    for (const auto& p : trace.samples)
      for (int a = 0; a < 3; ++a)
        for (const double v : {p.force_true[a], p.force_est[a]})
          if (std::isfinite(v)) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
          }
  }
  const double pad = 0.08 * (hi - lo);
  const Axes ax{t0, t1, lo - pad, hi + pad, 50, 28, 460, 180};
  std::ostringstream s;
  s << "<svg class=\"figure force\" id=\"force-" << index << "\" xmlns=\"http://www.w3.org/2000/svg\" width=\"600\" "
    << "height=\"250\" viewBox=\"0 0 600 250\">";
  s << "<text x=\"" << px(ax.left) << "\" y=\"16\" font-weight=\"bold\">" << esc(trace.method) << ", force "
    << force_label(trace.force) << ", seed " << trace.seed << "</text>";
  s << ax.frame("sim time (s)", "force (m/s\xc2\xb2)");
  const char* axis_colour[3] = {"#e41a1c", "#4daf4a", "#377eb8"};
  const char* axis_name[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    for (const bool est : {false, true}) {
      s << "<polyline class=\"" << (est ? "est" : "true") << "\" fill=\"none\" stroke=\"" << axis_colour[a]
        << "\" stroke-width=\"" << (est ? "1.5" : "2") << "\"" << (est ? " stroke-dasharray=\"5,3\"" : "")
        << " points=\"";
      for (const auto& p : trace.samples) {
        const double v = est ? p.force_est[a] : p.force_true[a];
        if (std::isfinite(v)) s << px(ax.X(p.t_s)) << "," << px(ax.Y(v)) << " ";
      }
      s << "\"/>";
    }
  for (int a = 0; a < 3; ++a)
    s << "<line x1=\"525\" y1=\"" << (40 + 16 * a) << "\" x2=\"543\" y2=\"" << (40 + 16 * a) << "\" stroke=\""
      << axis_colour[a] << "\" stroke-width=\"2\"/><text x=\"548\" y=\"" << (44 + 16 * a) << "\">" << axis_name[a]
      << "</text>";
  s << "<line x1=\"525\" y1=\"100\" x2=\"543\" y2=\"100\" stroke=\"#000\" stroke-width=\"2\"/><text x=\"548\" y=\"104\">"
       "true</text><line x1=\"525\" y1=\"116\" x2=\"543\" y2=\"116\" stroke=\"#000\" stroke-dasharray=\"5,3\"/>"
       "<text x=\"548\" y=\"120\">est.</text></svg>";
  return s.str();
}

}  // namespace

std::string render_report(const std::vector<ReportRow>& rows, const std::vector<ReportTrace>& traces,
                          const ReportWorld& world, const ReportOptions& options) {
  std::ostringstream s;
  s << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << esc(options.title)
    << "</title><style>body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:collapse}"
       "td,th{border:1px solid #ccc;padding:4px 8px;text-align:right;white-space:nowrap}th{background:#f4f4f4}td:nth-child(-n+2)"
       "{text-align:left}svg{font-size:11px;margin:6px}.panels{display:flex;flex-wrap:wrap}"
       "h2{margin-top:28px}</style></head><body>";
  s << "<h1>" << esc(options.title) << "</h1>";
  if (!options.subtitle.empty()) s << "<p>" << esc(options.subtitle) << "</p>";
  if (!world.scenario.empty()) s << "<p>Scenario: <b>" << esc(world.scenario) << "</b></p>";
  // Shared arrow marker for the zone force.
  s << "<svg width=\"0\" height=\"0\" style=\"position:absolute\"><defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" "
       "refX=\"8\" refY=\"5\" markerWidth=\"6\" markerHeight=\"6\" orient=\"auto-start-reverse\"><path d=\"M 0 0 L 10 5 "
       "L 0 10 z\" fill=\"#3182bd\"/></marker></defs></svg>";
  s << "<h2>Results</h2>" << table(rows);
  s << "<h2>Success rate vs force</h2>" << (rows.empty() ? "<p>No rows.</p>" : success_figure(rows));

  double ay_lim = 0.5;
  for (const auto& t : traces)
    for (const auto& p : t.samples)
      if (std::isfinite(p.a_cmd.y())) ay_lim = std::max(ay_lim, std::abs(p.a_cmd.y()));
  // Rows: force (by magnitude), columns: method.
  std::vector<const ReportTrace*> order;
  for (const auto& t : traces) order.push_back(&t);
  const auto methods = methods_of(rows, traces);
  const auto method_rank = [&](const std::string& m) {
    return std::find(methods.begin(), methods.end(), m) - methods.begin();
  };
  std::stable_sort(order.begin(), order.end(), [&](const ReportTrace* a, const ReportTrace* b) {
    const double fa = a->force ? a->force->norm() : -1, fb = b->force ? b->force->norm() : -1;
    if (fa != fb) return fa < fb;
    return method_rank(a->method) < method_rank(b->method);
  });
  s << "<h2>Trajectories through the wind zone (top view, coloured by commanded a<sub>y</sub>)</h2>";
  if (order.empty()) s << "<p>No traces.</p>";
  else s << colour_bar(ay_lim);
  s << "<div class=\"panels\">";
  int n = 0;
  for (const auto* t : order) {
    if (n >= options.max_trajectory_panels) break;
    s << trajectory_figure(*t, world, ay_lim, n++);
  }
  s << "</div><h2>Estimated vs true external force</h2><div class=\"panels\">";
  n = 0;
  for (const auto* t : order) {
    if (n >= options.max_force_panels) break;
    s << force_figure(*t, n++);
  }
  if (order.empty()) s << "<p>No traces.</p>";
  s << "</div></body></html>\n";
  return s.str();
}

std::string write_report(const std::string& dir, const std::vector<ReportRow>& rows,
                         const std::vector<ReportTrace>& traces, const ReportWorld& world,
                         const ReportOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("report: cannot create folder '" + dir + "': " + ec.message());
  const std::string path = (std::filesystem::path(dir) / "index.html").string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("report: cannot write '" + path + "'");
  out << render_report(rows, traces, world, options);
  out.close();
  if (!out) throw std::runtime_error("report: writing '" + path + "' failed");
  return path;
}

}  // namespace gust::viz
