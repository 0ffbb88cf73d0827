// sens CLI: running gnuplot, for `ocp solve --plots DIR` (ocp_plots.hpp) and
// `uncertainty --plot FILE` (uncertainty_command.hpp).
//
// No shell ever sees a user's input: gnuplot is started with posix_spawn and an argument vector
// ("gnuplot SCRIPT"), in a folder that the command made for itself, and reads and writes its files
// by relative names only; titles and labels enter the script as gnuplot single-quoted strings.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace sens::cli {

// The gnuplot executable on PATH, or an Error saying that `option` (e.g. "--plots") needs it: for
// the commands to check before the work.
[[nodiscard]] std::string find_gnuplot(std::string_view option);

// s as a gnuplot single-quoted string: 'Bob''s plot'.
[[nodiscard]] std::string gnuplot_quoted(std::string_view s);

// Runs `gnuplot script` in the folder dir (standard input /dev/null, standard output and error
// into dir/gnuplot.log, a new file) and waits for it. An Error naming `option` when gnuplot cannot
// be started or fails (its exit status or signal and the first line of its messages), and
// check_interrupted() when the user interrupted the command meanwhile.
void run_gnuplot(const std::string& gnuplot, const std::filesystem::path& dir, const std::string& script,
                 std::string_view option);

}  // namespace sens::cli
