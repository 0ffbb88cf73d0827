// sens CLI: `ocp solve --plots DIR`, PNG plots of a solution drawn by gnuplot.
//
// DIR receives states.png, controls.png, discrepancy.png, ground_track.png (the shuttle's ground
// track, the orbit raising's spiral), outputs.png for a model with outputs (the shuttle's heating
// rate, with the limit of its path constraint), and the data and script they come from
// (nodes.dat, interpolant.dat, plots.gp). Time axes are labelled with their unit, angles are
// plotted in degrees, the discrepancy on a log scale.
//
// gnuplot runs without a shell (posix_spawn with an argument vector, in a private staging folder
// inside DIR, with relative file names only), so DIR may be named anything ("Bob's plots",
// '$(rm -rf ~)'); its files are committed with the command's other outputs (output_file.hpp).
#pragma once

#include <sens/ocp/problem.hpp>
#include <sens/ocp/solution.hpp>
#include <string>
#include <vector>

#include "ocp_json.hpp"
#include "output_file.hpp"

namespace sens::cli {

// The files make_plots() writes into DIR for this problem.
[[nodiscard]] std::vector<std::string> plot_files(const ocp::OcpProblem& problem);

// `gnuplot` is the executable, from find_gnuplot("--plots") (gnuplot.hpp).
void make_plots(OutputSet& out, OutputSet::Handle folder, const std::string& gnuplot, const std::string& title,
                const OcpRun& run, const ocp::OcpProblem& problem, const ocp::OcpSolution& sol,
                const ocp::Discrepancy& disc);

}  // namespace sens::cli
