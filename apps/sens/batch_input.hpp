// sens CLI: the rows of `sens propagate --batch FILE` and the batch's progress line (docs/batch.md).
//
// FILE is either
//   CSV: a header row naming the columns, then one row per problem, cells separated by commas
//        (blanks around a cell are ignored; no quoting). The columns are the model's state names
//        (as `sens list --json` gives them under state_names), `tof`, `t0` and the model's
//        control names (control_names), in any order, each at most once. A column that is absent
//        takes the command-line value (--state / --elements, --tof, --t0, --control); a state
//        without --state or --elements needs every state column.
//   JSON: an array of states, each an array of state_dim numbers (a file whose first non-blank
//        character is '['); t0, tof and the controls come from the command line.
// Refused before any work, naming the file, the line and row and the column: an empty file, a
// header without rows, an unknown or repeated column name, a row with another number of cells than
// the header, a cell that is not a finite number (NaN, inf, text, empty), and for JSON a parse
// error (with its byte offset), an element that is not an array of state_dim numbers.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

namespace sens::cli {

struct BatchRows {
  std::vector<Problem> problems;     // one per row, in file order
  std::vector<std::string> columns;  // CSV: the header's names; JSON: the state names
  std::string format;                // "csv" or "json"
};

// `base` is the command-line problem (its x0 may be empty when every state column is given, its
// tf - t0 is --tof when `have_tof`); each row starts from it.
BatchRows read_batch_file(const std::string& path, const Dynamics& dynamics, const Problem& base, bool have_state,
                          bool have_tof);

// The batch's progress on standard error, one line rewritten with '\r' (at most 10 times a
// second), when `forced` (--progress) or when standard error is a terminal and the batch has lasted
// more than a second:  "sens: batch 120 of 1000 rows done (12.0 %)". Returns false once a signal
// arrived (the batch is then cancelled). finish() clears the line.
class BatchProgress {
 public:
  explicit BatchProgress(bool forced);
  ~BatchProgress();
  BatchProgress(const BatchProgress&) = delete;
  BatchProgress& operator=(const BatchProgress&) = delete;
  bool operator()(std::size_t done, std::size_t total);
  void finish() noexcept;

 private:
  struct State;
  std::unique_ptr<State> m_state;
};

}  // namespace sens::cli
