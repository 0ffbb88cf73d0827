#include "ocp_plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sens/error.hpp>
#include <sstream>

#include "gnuplot.hpp"

namespace sens::cli {

namespace fs = std::filesystem;

namespace {

// Columns of the data files: t, the states, the controls, the outputs (then, in nodes.dat, the
// discrepancy per state).
struct Layout {
  int ns, nc, no;
  [[nodiscard]] int state(int k) const { return 2 + k; }
  [[nodiscard]] int control(int c) const { return 2 + ns + c; }
  [[nodiscard]] int output(int o) const { return 2 + ns + nc + o; }
  [[nodiscard]] int discrepancy(int k) const { return 2 + ns + nc + no + k; }
};

// "phi [rad]" -> the column in degrees and the label "phi [deg]".
std::pair<std::string, std::string> axis(const std::string& name, int column) {
  const std::string rad = " [rad]";
  if (name.size() > rad.size() && name.compare(name.size() - rad.size(), rad.size(), rad) == 0)
    return {fmt::format("(${}*180/pi)", column), name.substr(0, name.size() - rad.size()) + " [deg]"};
  return {std::to_string(column), name};
}

std::string name_of(const std::vector<std::string>& names, int k, const char* fallback) {
  return k < static_cast<int>(names.size()) ? names[k] : fmt::format("{}{}", fallback, k);
}

// The outputs of the models the CLI solves, with their units.
std::string output_label(const std::string& name) {
  return name == "heating_rate" ? "heating rate q [BTU/ft^2/s]" : name;
}

std::string time_label(const OcpRun& run) { return run.problem == "shuttle" ? "t [s]" : "t [nondimensional]"; }

std::string data_files(const ocp::OcpProblem& p, const ocp::OcpSolution& s, const ocp::Discrepancy& d,
                       std::string& interpolant) {
  const Dynamics& dyn = *p.dynamics;
  const int n = s.nodes, ns = s.state_dim, nc = s.control_dim, no = dyn.output_dim();
  const std::vector<double> params = p.params.empty() ? default_parameters(dyn) : p.params;
  std::vector<double> x(ns), u(std::max(nc, 1)), y(std::max(no, 1));
  auto line = [&](double t, const double* xs, const double* us) {
    std::string l = fmt::format("{}", t);
    for (int k = 0; k < ns; ++k) l += fmt::format(" {}", xs[k]);
    for (int c = 0; c < nc; ++c) l += fmt::format(" {}", us[c]);
    if (no > 0) dyn.outputs(t, xs, us, params.data(), y.data());
    for (int o = 0; o < no; ++o) l += fmt::format(" {}", y[o]);
    return l;
  };
  std::string nodes =
      fmt::format("# t states({}) controls({}) outputs({}) |propagated - optimised|({})\n", ns, nc, no, ns);
  for (int i = 0; i <= n; ++i) {
    nodes += line(s.t[i], &s.states[i * ns], nc > 0 ? &s.controls[i * nc] : u.data());
    for (int k = 0; k < ns; ++k)
      nodes += fmt::format(" {}", std::fabs(d.propagated[i * ns + k] - s.states[i * ns + k]));
    nodes += '\n';
  }
  interpolant = fmt::format("# t states({}) controls({}) outputs({}), the interpolants\n", ns, nc, no);
  const int m = 10 * n;
  for (int k = 0; k <= m; ++k) {
    const double t = s.t0 + (s.tf - s.t0) * k / m;
    s.state_at(t, x.data());
    s.control_at(t, u.data());
    interpolant += line(t, x.data(), u.data()) + '\n';
  }
  return nodes;
}

std::string script(const std::string& title, const OcpRun& run, const ocp::OcpProblem& p, const ocp::OcpSolution& s) {
  const Dynamics& dyn = *p.dynamics;
  const Layout c{s.state_dim, s.control_dim, dyn.output_dim()};
  const int cols = c.ns > 4 ? 3 : 2;
  const std::string xlabel =
      "set xlabel " + gnuplot_quoted(time_label(run)) + fmt::format("\nset xrange [{}:{}]\n", s.t0, s.tf);
  std::ostringstream g;
  g << "set terminal pngcairo size 1400,900 noenhanced\nset grid\nset key off\n";
  // One panel: the interpolant as a line, the nodes as points, `extra` (more curves) after them.
  auto panel = [&](const std::string& label, const std::string& col, const std::string& extra) {
    g << "set title " << gnuplot_quoted(label) << "\nset ylabel " << gnuplot_quoted(label)
      << "\nplot 'interpolant.dat' u 1:" << col << " w l lw 2, 'nodes.dat' u 1:" << col << " w p pt 7 ps 0.6" << extra
      << "\n";
  };
  g << "set output 'states.png'\nset multiplot layout " << (c.ns + cols - 1) / cols << "," << cols << " title "
    << gnuplot_quoted(title + ": states (points: nodes, lines: interpolant)") << "\n"
    << xlabel;
  for (int k = 0; k < c.ns; ++k) {
    const auto [col, label] = axis(name_of(p.state_names, k, "x"), c.state(k));
    panel(label, col, "");
  }
  g << "unset multiplot\n";
  g << "set output 'controls.png'\nset multiplot layout 1," << c.nc << " title " << gnuplot_quoted(title + ": controls")
    << "\n"
    << xlabel;
  for (int k = 0; k < c.nc; ++k) {
    const auto [col, label] = axis(name_of(p.control_names, k, "u"), c.control(k));
    panel(label, col, "");
  }
  g << "unset multiplot\n";
  // The discrepancy spans many decades: a log scale, without the exact zero at t0.
  g << "set output 'discrepancy.png'\nset logscale y\nset format y '%.0e'\nset multiplot layout "
    << (c.ns + cols - 1) / cols << "," << cols << " title "
    << gnuplot_quoted(title + ": |propagated - optimised| at the nodes (RK8(7)13M)") << "\n"
    << xlabel;
  for (int k = 0; k < c.ns; ++k) {
    const auto [col, label] = axis(name_of(p.state_names, k, "x"), c.discrepancy(k));
    const std::string value = col.front() == '(' ? col : "$" + col;
    g << "set title " << gnuplot_quoted(label) << "\nset ylabel " << gnuplot_quoted("|error| of " + label)
      << "\nplot 'nodes.dat' u 1:(" << value << " > 0 ? " << value << " : 1/0) w lp pt 7 ps 0.5\n";
  }
  g << "unset multiplot\nunset logscale y\nset format y '% h'\n";
  if (c.no > 0) {
    g << "set output 'outputs.png'\nset multiplot layout 1," << c.no << " title "
      << gnuplot_quoted(title + ": model outputs (dashed: the path constraint's limit)") << "\n"
      << xlabel;
    for (int o = 0; o < c.no; ++o) {
      const std::string label = output_label(dyn.output_names()[static_cast<std::size_t>(o)]);
      std::string limits;
      for (const auto& pc : p.path) {
        if (pc.output != o) continue;
        if (std::isfinite(pc.hi)) limits += fmt::format(", {} w l dt 2 lw 2", pc.hi);
        if (std::isfinite(pc.lo)) limits += fmt::format(", {} w l dt 2 lw 2", pc.lo);
      }
      panel(label, std::to_string(c.output(o)), limits);
    }
    g << "unset multiplot\n";
  }
  g << "set output 'ground_track.png'\nunset xlabel\nset autoscale x\n";
  if (c.ns == 6) {  // the shuttle: longitude / latitude in degrees
    g << "set title " << gnuplot_quoted(title + ": ground track")
      << "\nset xlabel 'longitude [deg]'\nset ylabel 'latitude [deg]'\nplot 'interpolant.dat' u "
         "($3*180/pi):($4*180/pi) "
         "w l lw 2\n";
  } else {  // orbit raising: the spiral in the orbital plane
    g << "set title " << gnuplot_quoted(title + ": trajectory")
      << "\nset size ratio -1\nset xlabel 'x'\nset ylabel 'y'\nplot 'interpolant.dat' u ($2*cos($3)):($2*sin($3)) w l "
         "lw 2\n";
  }
  return g.str();
}

}  // namespace

std::vector<std::string> plot_files(const ocp::OcpProblem& problem) {
  std::vector<std::string> files = {"states.png", "controls.png",    "discrepancy.png", "ground_track.png",
                                    "nodes.dat",  "interpolant.dat", "plots.gp"};
  if (problem.dynamics && problem.dynamics->output_dim() > 0) files.push_back("outputs.png");
  return files;
}

void make_plots(OutputSet& out, OutputSet::Handle folder, const std::string& gnuplot, const std::string& title,
                const OcpRun& run, const ocp::OcpProblem& p, const ocp::OcpSolution& s, const ocp::Discrepancy& d) {
  const fs::path dir = out.staging_folder(folder);
  std::string interpolant;
  write_new_file(dir / "nodes.dat", data_files(p, s, d, interpolant));
  write_new_file(dir / "interpolant.dat", interpolant);
  write_new_file(dir / "plots.gp", script(title, run, p, s));

  // gnuplot plots.gp, in the staging folder, its messages in gnuplot.log: no shell.
  run_gnuplot(gnuplot, dir, "plots.gp", "--plots");
  for (const auto& f : plot_files(p)) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / f, ec))
      throw Error(ErrorKind::unsupported, fmt::format("--plots: gnuplot did not write {}", f));
    out.adopt(folder, f);
  }
}

}  // namespace sens::cli
