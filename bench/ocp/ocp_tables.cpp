// The dual-number paper's IPOPT tables (Table 2: shuttle, Table 4: orbit raising) reproduced with
// sens's transcription: for each problem, rows CD3, CD5, CD7, CS, DS with IPOPT's quasi-Newton
// Hessian (the paper's setting) and DS with the exact hyper-dual Hessian (ours), at 100, 200 and
// 300 nodes: mean and max discrepancy of the first state (altitude h in ft, radius r in LU) between
// the optimised nodes and the RK8(7)13M propagation of the interpolated controls, IPOPT
// iterations, CPU seconds. 100 nodes start cold (the problem's documented guess); 200 and 300 start
// from the same row's 100-node solution (paper Sec. IV.C). Models are loaded as plugins.
//
//   sens_ocp_tables [--out DIR] [--problems shuttle,orbit_raising] [--nodes 100,200,300]
//                   [--rows cd3,cd5,cd7,cs,ds,ds-exact] [--lbfgs-max-cpu S] [--max-cpu S] [--append]
//
// Writes DIR/ocp_tables.csv (one line per solve, appended as it goes) and DIR/ocp_tables.md;
// --append keeps the lines already in the CSV (a run in several parts) and tabulates them all.
// The 200- and 300-node solves of a row start from that row's 100-node result, converged or not
// (the quasi-Newton rows hit the CPU cap on the shuttle).
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sens/error.hpp>
#include <sens/ocp/problems.hpp>
#include <sens/ocp/solver.hpp>
#include <sens/plugin/registry.hpp>
#include <sstream>
#include <string>
#include <vector>

using namespace sens;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

struct Row {
  std::string key, label;
  ocp::JacobianScheme jacobian;
  ocp::HessianMode hessian;
};

const std::vector<Row>& all_rows() {
  static const std::vector<Row> rows = {
      {"cd3", "CD3", ocp::JacobianScheme::cd3, ocp::HessianMode::lbfgs},
      {"cd5", "CD5", ocp::JacobianScheme::cd5, ocp::HessianMode::lbfgs},
      {"cd7", "CD7", ocp::JacobianScheme::cd7, ocp::HessianMode::lbfgs},
      {"cs", "CS", ocp::JacobianScheme::complex_step, ocp::HessianMode::lbfgs},
      {"ds", "DS", ocp::JacobianScheme::dual, ocp::HessianMode::lbfgs},
      {"ds-exact", "DS + exact Hessian", ocp::JacobianScheme::dual, ocp::HessianMode::exact}};
  return rows;
}

struct Record {
  std::string problem, row;
  int nodes = 0;
  bool warm = false;
  double mean = 0, max = 0, cpu = 0, wall = 0, objective = 0, tf = 0;
  int iterations = 0;
  bool converged = false;
  std::string status;
};

std::string cell_num(double v) {
  if (v == 0.0) return "0";
  if (std::fabs(v) >= 1e4 || std::fabs(v) < 1e-3) return fmt::format("{:.3e}", v);
  return fmt::format("{:.4g}", v);
}

// The BLAS libraries mapped into this process (from /proc/self/maps), e.g. OpenBLAS or the
// reference libblas.so.3, for the record.
std::string blas_in_use() {
  std::ifstream maps("/proc/self/maps");
  std::vector<std::string> found;
  for (std::string line; std::getline(maps, line);) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    if (path.find("blas") == std::string::npos) continue;
    bool seen = false;
    for (const auto& f : found) seen = seen || f == path;
    if (!seen) found.push_back(path);
  }
  std::string out;
  for (const auto& f : found) out += (out.empty() ? "" : ", ") + f;
  return out.empty() ? "unknown" : out;
}

void write_markdown(const std::string& path, const std::vector<Record>& recs, const std::vector<std::string>& problems,
                    const std::vector<int>& nodes, const std::vector<Row>& rows) {
  std::ofstream md(path);
  md << "# The dual-number paper's IPOPT tables, reproduced by sens\n\n"
     << "Produced by `bench/ocp/run_tables.sh` (see bench/ocp/README.md). Discrepancy: |propagated - optimised| of "
        "the first state at the nodes (shuttle: altitude h in ft; orbit raising: radius r in LU), the controls' "
        "interpolant propagated with RK8(7)13M. CPU: process CPU seconds of the IPOPT solve. 100 nodes start cold, "
        "200 and 300 from the row's 100-node solution: primal-dual (multipliers interpolated too) when that solution "
        "converged, primal only when it did not (docs/ocp.md, \"Warm start\"). A cell marked * did not converge "
        "(IPOPT's status in the CSV).\n\nBLAS in use: "
     << blas_in_use() << ".\n\n";
  for (const auto& p : problems) {
    md << "## " << p << "\n\n| scheme |";
    for (int n : nodes) md << " " << n << ": mean | max | iter | CPU s |";
    md << "\n|---|";
    for (std::size_t k = 0; k < nodes.size(); ++k) md << "---|---|---|---|";
    md << "\n";
    for (const auto& r : rows) {
      bool any = false;
      for (const auto& rec : recs) any = any || (rec.problem == p && rec.row == r.key);
      if (!any) continue;
      md << "| " << r.label << (r.hessian == ocp::HessianMode::lbfgs ? " (lbfgs)" : "") << " |";
      for (int n : nodes) {
        const Record* f = nullptr;
        for (const auto& rec : recs)
          if (rec.problem == p && rec.row == r.key && rec.nodes == n) f = &rec;
        if (!f) {
          md << " - | - | - | - |";
          continue;
        }
        const std::string star = f->converged ? "" : "*";
        md << " " << cell_num(f->mean) << star << " | " << cell_num(f->max) << star << " | " << f->iterations << star
           << " | " << fmt::format("{:.2f}", f->cpu) << star << " |";
      }
      md << "\n";
    }
    md << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "bench/results/ocp";
  std::vector<std::string> problems = {"shuttle", "orbit_raising"};
  std::vector<int> nodes = {100, 200, 300};
  std::vector<std::string> row_keys = {"cd3", "cd5", "cd7", "cs", "ds", "ds-exact"};
  double lbfgs_max_cpu = 300, max_cpu = 900;
  bool append = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--out")
      out = next();
    else if (a == "--problems")
      problems = split(next());
    else if (a == "--nodes") {
      nodes.clear();
      for (const auto& s : split(next())) nodes.push_back(std::stoi(s));
    } else if (a == "--rows")
      row_keys = split(next());
    else if (a == "--lbfgs-max-cpu")
      lbfgs_max_cpu = std::stod(next());
    else if (a == "--max-cpu")
      max_cpu = std::stod(next());
    else if (a == "--append")
      append = true;
    else {
      std::cerr
          << "unknown argument " << a
          << "; accepted: --out DIR --problems LIST --nodes LIST --rows LIST --lbfgs-max-cpu S --max-cpu S --append\n";
      return 2;
    }
  }
  std::vector<Row> rows;
  for (const auto& key : row_keys) {
    bool found = false;
    for (const auto& r : all_rows())
      if (r.key == key) {
        rows.push_back(r);
        found = true;
      }
    if (!found) {
      std::cerr << "unknown row " << key << "; accepted: cd3, cd5, cd7, cs, ds, ds-exact\n";
      return 2;
    }
  }
  ocp::retain_freed_memory();  // MUMPS re-allocates its workspace at every factorisation (solver.hpp)
  try {
    const Registry reg;
    std::vector<Record> recs;
    const std::string csv_path = out + "/ocp_tables.csv";
    if (append) {
      std::ifstream old(csv_path);
      std::string line;
      std::getline(old, line);  // header
      while (std::getline(old, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string item; std::getline(ss, item, ',');) f.push_back(item);
        if (f.size() < 15) continue;
        Record rec;
        rec.problem = f[0];
        rec.row = f[1];
        rec.nodes = std::stoi(f[4]);
        rec.warm = f[5] == "warm";
        rec.mean = std::stod(f[6]);
        rec.max = std::stod(f[7]);
        rec.iterations = std::stoi(f[8]);
        rec.cpu = std::stod(f[9]);
        rec.wall = std::stod(f[10]);
        rec.objective = std::stod(f[11]);
        rec.tf = std::stod(f[12]);
        rec.converged = f[13] == "yes";
        rec.status = f[14];
        recs.push_back(rec);
      }
    }
    std::ofstream csv(csv_path, append ? std::ios::app : std::ios::trunc);
    if (!append)
      csv << "problem,row,jacobian,hessian,nodes,start,mean_discrepancy,max_discrepancy,iterations,cpu_seconds,"
             "wall_seconds,objective,tf,converged,status\n";
    std::map<std::string, ocp::OcpProblem> problem_of;
    for (const auto& pname : problems) problem_of.emplace(pname, ocp::make_problem(reg, pname, true));
    // Rows in the order given (the run order), problems inside; the tables list rows in the
    // paper's order whatever the run order.
    for (const auto& r : rows) {
      for (const auto& pname : problems) {
        const ocp::OcpProblem& problem = problem_of.at(pname);
        ocp::OcpSolution first;
        bool have_first = false;
        for (int n : nodes) {
          ocp::SolveOptions o;
          o.jacobian = r.jacobian;
          o.hessian = r.hessian;
          const double cap = r.hessian == ocp::HessianMode::lbfgs ? lbfgs_max_cpu : max_cpu;
          o.ipopt = {{"max_cpu_time", fmt::format("{}", cap)}};
          if (have_first) o.warm_start = &first;
          const ocp::OcpSolution s = ocp::solve(problem, n, o);
          Record rec;
          rec.problem = pname;
          rec.row = r.key;
          rec.nodes = n;
          rec.warm = have_first;
          rec.iterations = s.iterations;
          rec.cpu = s.cpu_seconds;
          rec.wall = s.wall_seconds;
          rec.objective = s.objective;
          rec.tf = s.tf;
          rec.converged = s.converged;
          rec.status = s.status;
          if (!s.states.empty()) {
            const ocp::Discrepancy d = ocp::discrepancy(problem, s);
            rec.mean = d.mean[0];
            rec.max = d.max[0];
          }
          csv << fmt::format("{},{},{},{},{},{},{:.6e},{:.6e},{},{:.3f},{:.3f},{:.12g},{:.8g},{},\"{}\"\n", pname,
                             r.key, ocp::to_string(r.jacobian), ocp::to_string(r.hessian), n,
                             rec.warm ? "warm" : "cold", rec.mean, rec.max, rec.iterations, rec.cpu, rec.wall,
                             rec.objective, rec.tf, rec.converged ? "yes" : "no", rec.status);
          csv.flush();
          std::cout << fmt::format(
                           "{:<14} {:<9} n={:<4} {} iter={:<5} cpu={:8.2f}s  objective={:.10g} tf={:.6g}  "
                           "discrepancy mean={:.3e} max={:.3e}  {}\n",
                           pname, r.key, n, rec.warm ? "warm" : "cold", rec.iterations, rec.cpu, rec.objective, rec.tf,
                           rec.mean, rec.max, rec.status)
                    << std::flush;
          recs.push_back(rec);
          write_markdown(out + "/ocp_tables.md", recs, problems, nodes, all_rows());
          if (!have_first && !s.states.empty()) {
            first = s;
            have_first = true;
          }
        }
      }
    }
  } catch (const Error& e) {
    std::cerr << "sens_ocp_tables: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
