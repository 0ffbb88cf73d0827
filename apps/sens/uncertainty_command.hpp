// sens CLI: `sens uncertainty`, a Gaussian initial state mapped to tf (docs/batch.md).
//
//   sens uncertainty --model M [--backend B] (--state ... | --elements ...) --tof T [--t0 T0]
//                    (--sigma-pos S --sigma-vel V | --covariance FILE) [--order 1|2]
//                    [--monte-carlo N [--seed K] [--sampler B] [--threads N]]
//                    [--json PATH|-] [--plot PNG [--plane rt|xy|xz|yz]] [--progress]
//
// The mean (--state / --elements) is propagated with its STM and, at --order 2 (the default), its
// STT by B (default hyperdual); the covariance (a diagonal from --sigma-pos / --sigma-vel for a
// model whose state is Cartesian position and velocity, or n rows of n numbers from FILE, CSV or
// blank-separated, or a JSON array of n arrays) is mapped to first and second order
// (sens/uncertainty.hpp, Park and Scheeres 2006), and with --monte-carlo N that many samples of the
// initial Gaussian (seed K, default 1) are propagated as one batch by the sampler (default
// variational, state only) for their sample mean and covariance. Prints the three means and
// standard deviations and how far the expansions are from the Monte Carlo; --json writes all of
// it; --plot writes a PNG (gnuplot, run without a shell) of the final position cloud projected on
// a plane (rt: radial / transverse at the nominal final state, the default; or xy, xz, yz) with
// the 3-sigma ellipses of first order, second order and the samples.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <sens/plugin/registry.hpp>

namespace sens::cli {

struct UncertaintyCommand;

std::shared_ptr<UncertaintyCommand> add_uncertainty_command(CLI::App& app);
bool uncertainty_command_selected(const UncertaintyCommand& cmd);
int run_uncertainty_command(const sens::Registry& registry, const UncertaintyCommand& cmd);

}  // namespace sens::cli
