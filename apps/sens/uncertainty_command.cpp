#include "uncertainty_command.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sens/error.hpp>
#include <sens/uncertainty.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "batch_input.hpp"
#include "cli_input.hpp"
#include "gnuplot.hpp"
#include "output_file.hpp"
#include "result_format.hpp"
#include "run_control.hpp"

namespace sens::cli {

namespace fs = std::filesystem;

struct UncertaintyCommand {
  CLI::App* cmd = nullptr;
  std::string model, backend = "hyperdual", sampler = "variational", json, plot, plane = "rt";
  std::string sigma_pos, sigma_vel, covariance, monte_carlo = "0", seed = "1", threads;
  ProblemArgs args;
};

std::shared_ptr<UncertaintyCommand> add_uncertainty_command(CLI::App& app) {
  auto c = std::make_shared<UncertaintyCommand>();
  c->args.order = 2;
  c->cmd = app.add_subcommand("uncertainty",
                              "map a Gaussian initial state to tf with the STM and STT, and check it by Monte Carlo");
  c->cmd->add_option("--model", c->model, "model plugin name or .so path")->required();
  c->cmd->add_option("--backend", c->backend, "backend for the STM and STT (default hyperdual)");
  add_problem_options(*c->cmd, c->args, false);
  c->cmd->add_option("--sigma-pos", c->sigma_pos, "standard deviation of each position component (diagonal)");
  c->cmd->add_option("--sigma-vel", c->sigma_vel, "standard deviation of each velocity component (diagonal)");
  c->cmd->add_option("--covariance", c->covariance,
                     "the initial covariance from FILE: n rows of n numbers (commas or blanks) or a JSON array");
  c->cmd->add_option("--monte-carlo", c->monte_carlo, "samples of the Monte Carlo check (default 0: none)");
  c->cmd->add_option("--seed", c->seed, "seed of the samples' std::mt19937_64 (default 1)");
  c->cmd->add_option("--sampler", c->sampler, "backend that propagates the samples (default variational)");
  c->cmd->add_option("--threads", c->threads, "CPU threads for the samples (default: the cores)");
  c->cmd->add_option("--json", c->json, "write everything as JSON to PATH, or - for standard output");
  c->cmd->add_option("--plot", c->plot, "write a PNG of the final position cloud and the 3-sigma ellipses");
  c->cmd->add_option("--plane", c->plane, "plane of --plot: rt (radial/transverse, default), xy, xz, yz");
  return c;
}

bool uncertainty_command_selected(const UncertaintyCommand& cmd) { return cmd.cmd->parsed(); }

namespace {

[[noreturn]] void refuse(const std::string& message) { throw Error(ErrorKind::invalid_input, message); }

long parse_positive_or_zero(const std::string& text, const std::string& what, double max) {
  const double v = parse_number(text, what);
  if (!(v >= 0.0) || v > max || v != std::floor(v))
    refuse(fmt::format("{} must be an integer from 0 to {:.0f}, but '{}' was given", what, max, text));
  return static_cast<long>(v);
}

std::string read_text(const std::string& flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(fmt::format("{} {}: cannot open the file: {}", flag, path, std::strerror(errno)));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// n rows of n numbers: a JSON array of arrays, or lines of numbers separated by commas or blanks
// (blank lines and lines starting with '#' skipped).
Eigen::MatrixXd read_covariance(const std::string& path, int n) {
  const std::string text = read_text("--covariance", path);
  std::vector<std::vector<double>> rows;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) refuse(fmt::format("--covariance {}: the file is empty", path));
  if (text[first] == '[') {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      refuse(fmt::format("--covariance {}: not valid JSON at byte {}: {}", path, e.byte, e.what()));
    }
    if (!j.is_array()) refuse(fmt::format("--covariance {}: expected an array of {} rows", path, n));
    for (std::size_t r = 0; r < j.size(); ++r) {
      if (!j[r].is_array()) refuse(fmt::format("--covariance {}: row {} is not an array", path, r + 1));
      std::vector<double> row;
      for (std::size_t c = 0; c < j[r].size(); ++c) {
        if (!j[r][c].is_number())
          refuse(fmt::format("--covariance {}: row {}, column {}: expected a number, but a {} was given", path, r + 1,
                             c + 1, j[r][c].type_name()));
        row.push_back(j[r][c].get<double>());
      }
      rows.push_back(std::move(row));
    }
  } else {
    std::istringstream in(text);
    std::size_t line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      for (char& ch : line)
        if (ch == ',' || ch == '\t' || ch == '\r') ch = ' ';
      std::istringstream cells(line);
      std::vector<std::string> items{std::istream_iterator<std::string>(cells), std::istream_iterator<std::string>()};
      if (items.empty() || items.front().front() == '#') continue;
      std::vector<double> row;
      for (std::size_t c = 0; c < items.size(); ++c)
        row.push_back(parse_number(items[c], fmt::format("--covariance {}: line {}, column {}", path, line_no, c + 1)));
      rows.push_back(std::move(row));
    }
  }
  if (rows.size() != static_cast<std::size_t>(n))
    refuse(fmt::format("--covariance {}: {} rows; expected {} (the state dimension)", path, rows.size(), n));
  Eigen::MatrixXd p(n, n);
  for (int r = 0; r < n; ++r) {
    if (rows[static_cast<std::size_t>(r)].size() != static_cast<std::size_t>(n))
      refuse(fmt::format("--covariance {}: row {} has {} numbers; expected {}", path, r + 1,
                         rows[static_cast<std::size_t>(r)].size(), n));
    for (int c = 0; c < n; ++c) p(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  }
  return p;
}

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    std::vector<double> row(static_cast<std::size_t>(m.cols()));
    for (Eigen::Index j = 0; j < m.cols(); ++j) row[static_cast<std::size_t>(j)] = m(i, j);
    out.push_back(row);
  }
  return out;
}

nlohmann::json gaussian_json(const Gaussian& g) {
  nlohmann::json j;
  j["mean"] = std::vector<double>(g.mean.data(), g.mean.data() + g.mean.size());
  j["covariance"] = matrix_json(g.covariance);
  return j;
}

// The plane of the plot: two orthonormal 3-vectors (rows) and the axis labels.
struct Plane {
  Eigen::Matrix<double, 2, 3> basis;
  std::string x_label, y_label;
};

Plane plot_plane(const std::string& name, const Eigen::VectorXd& xf) {
  Plane p;
  p.basis.setZero();
  if (name == "xy" || name == "xz" || name == "yz") {
    const int a = name[0] - 'x', b = name[1] - 'x';
    p.basis(0, a) = 1.0;
    p.basis(1, b) = 1.0;
    p.x_label = fmt::format("d{} [km]", name[0]);
    p.y_label = fmt::format("d{} [km]", name[1]);
    return p;
  }
  const Eigen::Vector3d r = xf.head(3), v = xf.segment(3, 3);
  const Eigen::Vector3d rh = r.normalized(), h = r.cross(v).normalized(), t = h.cross(rh);
  p.basis.row(0) = rh.transpose();
  p.basis.row(1) = t.transpose();
  p.x_label = "radial [km]";
  p.y_label = "transverse (along-track) [km]";
  return p;
}

// The 3-sigma ellipse (Mahalanobis distance 3) of the projected Gaussian, relative to `origin`.
std::string ellipse_data(const Gaussian& g, const Plane& plane, const Eigen::Vector3d& origin) {
  const Eigen::Vector2d c = plane.basis * (g.mean.head(3) - origin);
  const Eigen::Matrix2d cov = plane.basis * g.covariance.topLeftCorner(3, 3) * plane.basis.transpose();
  const Eigen::LLT<Eigen::Matrix2d> llt(cov);
  std::string out;
  if (llt.info() != Eigen::Success) return out;
  const Eigen::Matrix2d l = llt.matrixL();
  for (int k = 0; k <= 360; ++k) {
    const double a = k * M_PI / 180.0;
    const Eigen::Vector2d q = c + 3.0 * l * Eigen::Vector2d(std::cos(a), std::sin(a));
    out += fmt::format("{:.10g} {:.10g}\n", q(0), q(1));
  }
  return out;
}

// A private folder removed with its files at the end of the scope.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "sens-uncertainty-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw Error(ErrorKind::invalid_input,
                  fmt::format("--plot: cannot make a scratch folder: {}", std::strerror(errno)));
    m_path = pattern;
  }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(m_path, ec);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  [[nodiscard]] const fs::path& path() const { return m_path; }

 private:
  fs::path m_path;
};

// Draws the PNG with gnuplot (posix_spawn, an argument vector, relative names in a private folder:
// no shell sees anything) and returns its bytes.
std::string draw_plot(const std::string& gnuplot, const std::string& title, const Plane& plane,
                      const UncertaintyResult& u, bool have_second) {
  const ScratchFolder dir;
  const Eigen::Vector3d origin = u.nominal.xf_vector().head(3);
  std::string cloud;
  for (const auto& s : u.samples_xf) {
    const Eigen::Vector2d q = plane.basis * (s.head(3) - origin);
    cloud += fmt::format("{:.10g} {:.10g}\n", q(0), q(1));
  }
  write_new_file(dir.path() / "cloud.dat", cloud);
  write_new_file(dir.path() / "first.dat", ellipse_data(u.first, plane, origin));
  if (have_second) write_new_file(dir.path() / "second.dat", ellipse_data(u.second, plane, origin));
  if (u.samples > 1) write_new_file(dir.path() / "mc.dat", ellipse_data(u.monte_carlo, plane, origin));
  std::string g = "set terminal pngcairo size 1200,900 noenhanced\nset output 'plot.png'\nset grid\n";
  g += "set key outside bottom center horizontal\n";
  g += "set title " + gnuplot_quoted(title) + "\n";
  g += "set xlabel " + gnuplot_quoted(plane.x_label) + "\nset ylabel " + gnuplot_quoted(plane.y_label) + "\n";
  std::vector<std::string> curves;
  if (!u.samples_xf.empty())
    curves.push_back(fmt::format("'cloud.dat' w p pt 7 ps 0.15 lc rgb '#7090c0' t {}",
                                 gnuplot_quoted(fmt::format("Monte Carlo samples ({})", u.samples))));
  curves.emplace_back("'first.dat' w l lw 2 lc rgb '#d03030' t '1st order 3-sigma (STM)'");
  if (have_second) curves.emplace_back("'second.dat' w l lw 2 lc rgb '#208020' t '2nd order 3-sigma (STT)'");
  if (u.samples > 1) curves.emplace_back("'mc.dat' w l lw 2 dt 2 lc rgb 'black' t 'sample covariance 3-sigma'");
  g += "plot ";
  for (std::size_t k = 0; k < curves.size(); ++k) g += (k ? ", " : "") + curves[k];
  g += "\n";
  write_new_file(dir.path() / "plot.gp", g);

  run_gnuplot(gnuplot, dir.path(), "plot.gp", "--plot");
  std::ifstream png(dir.path() / "plot.png", std::ios::binary);
  if (!png) throw Error(ErrorKind::unsupported, "--plot: gnuplot did not write the PNG");
  return {std::istreambuf_iterator<char>(png), std::istreambuf_iterator<char>()};
}

std::string vector_text(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format(" {:.12g}", v(i));
  return s;
}

std::string sigma_text(const Eigen::MatrixXd& p) {
  std::string s;
  for (Eigen::Index i = 0; i < p.rows(); ++i) s += fmt::format(" {:.6g}", std::sqrt(std::max(0.0, p(i, i))));
  return s;
}

}  // namespace

int run_uncertainty_command(const Registry& reg, const UncertaintyCommand& cmd) {
  if (!cmd.args.wrt.empty()) refuse("--wrt is an option of `sens propagate`; sens uncertainty maps the state only");
  if (!cmd.args.times.empty()) refuse("--times is an option of `sens propagate`; sens uncertainty maps to tf only");
  if (cmd.args.order != 1 && cmd.args.order != 2)
    refuse(fmt::format("--order must be 1 or 2, but {} was given", cmd.args.order));
  if (cmd.plane != "rt" && cmd.plane != "xy" && cmd.plane != "xz" && cmd.plane != "yz")
    refuse(fmt::format("--plane: expected rt, xy, xz or yz, but '{}' was given", cmd.plane));
  const long samples = parse_positive_or_zero(cmd.monte_carlo, "--monte-carlo", 1e8);
  if (samples == 1) refuse("--monte-carlo needs at least 2 samples for a covariance, but 1 was given");
  const long seed = parse_positive_or_zero(cmd.seed, "--seed", 9007199254740992.0);
  const int threads = cmd.threads.empty() ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))
                                          : static_cast<int>(parse_positive_or_zero(cmd.threads, "--threads", 4096));
  if (threads < 1) refuse("--threads must be at least 1, but 0 was given");
  const bool have_sigmas = !cmd.sigma_pos.empty() || !cmd.sigma_vel.empty();
  if (have_sigmas == !cmd.covariance.empty())
    refuse("give the initial covariance either as --sigma-pos and --sigma-vel or as --covariance FILE");

  const auto model_path = reg.resolve(PluginKind::model, cmd.model);
  const auto backend_path = reg.resolve(PluginKind::backend, cmd.backend);
  const auto sampler_path = reg.resolve(PluginKind::backend, cmd.sampler);
  std::vector<fs::path> inputs = {model_path, backend_path, sampler_path};
  if (!cmd.covariance.empty()) inputs.emplace_back(cmd.covariance);
  OutputSet out(inputs);
  const bool json = !cmd.json.empty();
  const auto json_target = json ? out.declare_file("--json", cmd.json) : 0;
  const bool plot = !cmd.plot.empty();
  const auto plot_target = plot ? out.declare_file("--plot", cmd.plot) : 0;
  const std::string gnuplot = plot ? find_gnuplot("--plot") : std::string();

  const auto d = reg.load_model(model_path.string());
  const auto b = reg.load_backend(backend_path.string());
  const auto sampler = reg.load_backend(sampler_path.string());
  const Problem p = build_problem(*d, cmd.args);
  const int n = d->state_dim();
  const bool cartesian = d->layout() == StateLayout::cartesian_mu;
  if (plot && !cartesian)
    refuse(
        fmt::format("--plot draws positions: it needs a model whose state is Cartesian position and velocity; "
                    "model '{}' is not",
                    d->name()));
  Eigen::MatrixXd p0;
  if (have_sigmas) {
    if (!cartesian)
      refuse(
          fmt::format("--sigma-pos and --sigma-vel need a model whose state is Cartesian position and velocity; "
                      "model '{}' is not: give --covariance FILE",
                      d->name()));
    if (cmd.sigma_pos.empty() || cmd.sigma_vel.empty()) refuse("give both --sigma-pos and --sigma-vel");
    const double sp = parse_number(cmd.sigma_pos, "--sigma-pos"), sv = parse_number(cmd.sigma_vel, "--sigma-vel");
    if (!(sp > 0.0)) refuse(fmt::format("--sigma-pos must be positive, but {} was given", cmd.sigma_pos));
    if (!(sv > 0.0)) refuse(fmt::format("--sigma-vel must be positive, but {} was given", cmd.sigma_vel));
    p0 = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < 3; ++i) p0(i, i) = sp * sp;
    for (int i = 3; i < 6; ++i) p0(i, i) = sv * sv;
  } else {
    p0 = read_covariance(cmd.covariance, n);
  }
  if (!b->computes(p.order))
    refuse(fmt::format("backend '{}' does not compute order {}; use --backend hyperdual or variational", b->name(),
                       p.order));

  const CooperativeScope cooperative;
  BatchProgress progress(cmd.args.progress);
  UncertaintyOptions o;
  o.monte_carlo = static_cast<std::size_t>(samples);
  o.seed = static_cast<std::uint64_t>(seed);
  o.sampler = sampler.get();
  o.batch.threads = threads;
  o.batch.progress = [&](std::size_t done, std::size_t total) { return progress(done, total); };
  o.keep_samples = plot;
  UncertaintyResult u;
  try {
    u = propagate_uncertainty(*d, *b, p, p0, o);
  } catch (const Error& e) {
    progress.finish();
    if (e.kind() == ErrorKind::cancelled) check_interrupted("during the Monte Carlo batch");
    throw;
  }
  progress.finish();
  check_interrupted("after the Monte Carlo batch");

  const bool second = p.order == 2;
  const std::string model_name(d->name()), backend_name(b->name());
  nlohmann::json j;
  j["model"] = model_name;
  j["backend"] = backend_name;
  j["order"] = p.order;
  j["x0"] = p.x0;
  j["t0"] = p.t0;
  j["tf"] = p.tf;
  j["covariance0"] = matrix_json(p0);
  j["nominal"] = result_json(model_name, backend_name, p.x0, u.nominal);
  j["first_order"] = gaussian_json(u.first);
  if (second) j["second_order"] = gaussian_json(u.second);
  std::string text = fmt::format("model {}  backend {}  order {}  t0 = {:.17g}  tf = {:.17g}\n", model_name,
                                 backend_name, p.order, p.t0, p.tf);
  text += "first order  (STM)      mean:" + vector_text(u.first.mean) + "\n";
  text += "                       sigma:" + sigma_text(u.first.covariance) + "\n";
  if (second) {
    text += "second order (STM+STT)  mean:" + vector_text(u.second.mean) + "\n";
    text += "                       sigma:" + sigma_text(u.second.covariance) + "\n";
  }
  if (samples > 0) {
    nlohmann::json mc = gaussian_json(u.monte_carlo);
    mc["samples"] = u.samples;
    mc["failed"] = u.failed;
    mc["seed"] = seed;
    mc["sampler"] = std::string(sampler->name());
    j["monte_carlo"] = mc;
    text += fmt::format("Monte Carlo ({} samples, {} failed, seed {}, {}) mean:", u.samples, u.failed, seed,
                        sampler->name()) +
            vector_text(u.monte_carlo.mean) + "\n";
    text += "                       sigma:" + sigma_text(u.monte_carlo.covariance) + "\n";
    // How far each expansion is from the samples, in the samples' own metric (whitened by their
    // covariance; uncertainty.hpp), and the plain distance of the position means.
    nlohmann::json cmp;
    auto compare = [&](const char* key, const char* label, const Gaussian& g) {
      const double mw = whitened_mean_distance(u.monte_carlo, g.mean);
      const double cw = whitened_covariance_distance(u.monte_carlo, g.covariance);
      const double mk = cartesian ? (g.mean - u.monte_carlo.mean).head(3).norm() : (g.mean - u.monte_carlo.mean).norm();
      cmp[key] = {{"mean_whitened", mw}, {"covariance_whitened", cw}, {"mean_distance", mk}};
      text += fmt::format("vs Monte Carlo, {}: mean {:.4g} and covariance {:.4g} (whitened); |mean diff| {:.6g}{}\n",
                          label, mw, cw, mk, cartesian ? " km (position)" : "");
    };
    compare("first_order", "first order ", u.first);
    if (second) compare("second_order", "second order", u.second);
    j["comparison"] = cmp;
  }
  if (plot) {
    const Plane plane = plot_plane(cmd.plane, u.nominal.xf_vector());
    const std::string title = fmt::format("{}: final positions after {:.6g} (relative to the nominal), {} samples",
                                          model_name, p.tf - p.t0, u.samples);
    out.set_text(plot_target, draw_plot(gnuplot, title, plane, u, second));
  }
  if (json) out.set_text(json_target, json_text(j));
  if (cmd.json != "-") out.append_stdout(text);
  out.commit();
  return 0;
}

}  // namespace sens::cli
