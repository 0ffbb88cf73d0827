#include "batch_input.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sens/error.hpp>
#include <sstream>

#include "cli_input.hpp"
#include "run_control.hpp"
#include "terminal_text.hpp"

namespace sens::cli {

namespace {

[[noreturn]] void refuse(const std::string& message) { throw Error(ErrorKind::invalid_input, message); }

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (;;) {
    const auto comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

// Where one column's values go.
struct Column {
  enum Kind { state, control, tof, t0 } kind;
  int index = 0;
};

BatchRows read_csv(const std::string& path, const std::string& text, const Dynamics& d, const Problem& base,
                   bool have_state, bool have_tof) {
  const int n = d.state_dim(), m = d.control_dim();
  std::map<std::string, Column> known;
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) {
    known[d.state_name(i)] = {Column::state, i};
    names.push_back(d.state_name(i));
  }
  known["tof"] = {Column::tof, 0};
  known["t0"] = {Column::t0, 0};
  names.emplace_back("tof");
  names.emplace_back("t0");
  for (int j = 0; j < m; ++j) {
    known[d.control_name(j)] = {Column::control, j};
    names.push_back(d.control_name(j));
  }

  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  while (!lines.empty() && trim(lines.back()).empty()) lines.pop_back();  // trailing blank lines
  if (lines.empty()) {
    refuse(fmt::format("--batch {}: the file is empty; expected a header row naming the columns ({})", path,
                       fmt::join(names, ", ")));
  }
  const std::vector<std::string> header = split_cells(lines[0]);
  std::vector<Column> columns;
  std::vector<bool> state_given(static_cast<std::size_t>(n), false);
  std::vector<bool> control_given(static_cast<std::size_t>(m), false);
  bool tof_given = false;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string& name = header[c];
    const auto it = known.find(name);
    if (it == known.end()) {
      refuse(fmt::format("--batch {}: line 1, column {}: unknown column name '{}'; model '{}' accepts {}", path, c + 1,
                         printable(name), d.name(), fmt::join(names, ", ")));
    }
    for (std::size_t e = 0; e < c; ++e) {
      if (header[e] == name)
        refuse(fmt::format("--batch {}: line 1: column '{}' is given twice (columns {} and {})", path, name, e + 1,
                           c + 1));
    }
    columns.push_back(it->second);
    if (it->second.kind == Column::state) state_given[static_cast<std::size_t>(it->second.index)] = true;
    if (it->second.kind == Column::control) control_given[static_cast<std::size_t>(it->second.index)] = true;
    if (it->second.kind == Column::tof) tof_given = true;
  }
  if (!have_state) {
    for (int i = 0; i < n; ++i) {
      if (!state_given[static_cast<std::size_t>(i)])
        refuse(fmt::format("--batch {}: state column '{}' is missing, and neither --state nor --elements gives it",
                           path, d.state_name(i)));
    }
  }
  if (!have_tof && !tof_given) refuse(fmt::format("--batch {}: no tof column, and --tof is not given", path));
  if (m > 0 && base.u.empty()) {
    for (int j = 0; j < m; ++j) {
      if (!control_given[static_cast<std::size_t>(j)])
        refuse(fmt::format("--batch {}: control column '{}' is missing, and --control is not given", path,
                           d.control_name(j)));
    }
  }
  if (lines.size() == 1) refuse(fmt::format("--batch {}: the file has a header row but no rows of problems", path));

  BatchRows out;
  out.format = "csv";
  out.columns = header;
  const double base_tof = base.tf - base.t0;
  for (std::size_t l = 1; l < lines.size(); ++l) {
    const std::vector<std::string> cells = split_cells(lines[l]);
    if (cells.size() != header.size()) {
      refuse(fmt::format("--batch {}: line {} (row {}) has {} cell{}, but the header names {} columns", path, l + 1, l,
                         cells.size(), cells.size() == 1 ? "" : "s", header.size()));
    }
    Problem p = base;
    if (p.x0.empty()) p.x0.assign(static_cast<std::size_t>(n), 0.0);  // every state column is given
    if (p.u.empty()) p.u.assign(static_cast<std::size_t>(m), 0.0);    // every control column is given
    std::optional<double> tof, t0;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string what = fmt::format("--batch {}: line {} (row {}), column '{}'", path, l + 1, l, header[c]);
      const double v = parse_number(cells[c], what);
      switch (columns[c].kind) {
        case Column::state:
          p.x0[static_cast<std::size_t>(columns[c].index)] = v;
          break;
        case Column::control:
          p.u[static_cast<std::size_t>(columns[c].index)] = v;
          break;
        case Column::tof:
          tof = v;
          break;
        case Column::t0:
          t0 = v;
          break;
      }
    }
    if (t0) p.t0 = *t0;
    p.tf = p.t0 + (tof ? *tof : base_tof);
    if (!std::isfinite(p.tf))
      refuse(fmt::format("--batch {}: line {} (row {}): t0 {} plus tof {} overflows", path, l + 1, l, p.t0,
                         tof ? *tof : base_tof));
    out.problems.push_back(std::move(p));
  }
  return out;
}

BatchRows read_json(const std::string& path, const std::string& text, const Dynamics& d, const Problem& base) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    refuse(fmt::format("--batch {}: not valid JSON at byte {}: {}", path, e.byte, e.what()));
  }
  const std::size_t n = static_cast<std::size_t>(d.state_dim());
  if (!j.is_array()) refuse(fmt::format("--batch {}: expected a JSON array of states", path));
  if (j.empty()) refuse(fmt::format("--batch {}: the array of states is empty", path));
  if (d.control_dim() > 0 && base.u.empty())
    refuse(fmt::format("--batch {}: model '{}' has controls; give --control (or use a CSV file with control columns)",
                       path, d.name()));
  BatchRows out;
  out.format = "json";
  for (std::size_t i = 0; i < n; ++i) out.columns.push_back(d.state_name(static_cast<int>(i)));
  for (std::size_t r = 0; r < j.size(); ++r) {
    const auto& row = j[r];
    if (!row.is_array() || row.size() != n) {
      refuse(fmt::format("--batch {}: row {} (element {} of the array) is {}; expected an array of {} numbers ({})",
                         path, r + 1, r, row.is_array() ? fmt::format("an array of {}", row.size()) : row.type_name(),
                         n, fmt::join(out.columns, ", ")));
    }
    Problem p = base;
    p.x0.assign(n, 0.0);
    for (std::size_t c = 0; c < n; ++c) {
      if (!row[c].is_number())
        refuse(fmt::format("--batch {}: row {}, column {} ('{}'): expected a number, but a {} was given", path, r + 1,
                           c + 1, out.columns[c], row[c].type_name()));
      p.x0[c] = row[c].get<double>();
    }
    out.problems.push_back(std::move(p));
  }
  return out;
}

}  // namespace

BatchRows read_batch_file(const std::string& path, const Dynamics& dynamics, const Problem& base, bool have_state,
                          bool have_tof) {
  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(fmt::format("--batch {}: cannot open the file: {}", path, std::strerror(errno)));
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) refuse(fmt::format("--batch {}: cannot read the file", path));
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '[') {
    if (!have_tof) refuse(fmt::format("--batch {}: a JSON batch takes tof from the command line: give --tof", path));
    return read_json(path, text, dynamics, base);
  }
  return read_csv(path, text, dynamics, base, have_state, have_tof);
}

struct BatchProgress::State {
  bool forced, terminal;
  std::chrono::steady_clock::time_point start, last_draw;
  bool drawn = false;
  std::size_t width = 0;
};

BatchProgress::BatchProgress(bool forced)
    : m_state(
          std::make_unique<State>(State{forced, isatty(STDERR_FILENO) == 1, std::chrono::steady_clock::now(), {}})) {
  m_state->last_draw = m_state->start;
}

BatchProgress::~BatchProgress() { finish(); }

bool BatchProgress::operator()(std::size_t done, std::size_t total) {
  if (interrupt_signal() != 0) return false;
  State& s = *m_state;
  if (!s.forced && !s.terminal) return true;
  const auto now = std::chrono::steady_clock::now();
  if (!s.forced && now - s.start < std::chrono::seconds(1)) return true;
  if (s.drawn && now - s.last_draw < std::chrono::milliseconds(100) && done < total) return true;
  const double percent = total == 0 ? 100.0 : 100.0 * static_cast<double>(done) / static_cast<double>(total);
  const std::string text = fmt::format("sens: batch {} of {} rows done ({:.1f} %)", done, total, percent);
  std::string line(1, '\r');
  line += text;
  if (text.size() < s.width) line.append(s.width - text.size(), ' ');
  ssize_t ignored = write(STDERR_FILENO, line.data(), line.size());
  (void)ignored;
  s.width = text.size();
  s.drawn = true;
  s.last_draw = now;
  return true;
}

void BatchProgress::finish() noexcept {
  if (!m_state->drawn) return;
  std::string blank(m_state->width + 2, ' ');
  blank.front() = blank.back() = '\r';
  ssize_t ignored = write(STDERR_FILENO, blank.data(), blank.size());
  (void)ignored;
  m_state->drawn = false;
  m_state->width = 0;
}

}  // namespace sens::cli
