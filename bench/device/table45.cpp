// The seed's Tables 4 and 5 (Arora, Russell, Vuduc): state only, state + STM, state + STM + STT of
// the seed orbit (a = 8300 km, e = 0.49, i = 35, raan = 20, argp = 9, nu = 0 deg, two-body) at
// the tolerance 1e-14, for TOF 4.25 ... 200 days, with `variational` (the CPU reference),
// `parallel` (CPU threads) and `cuda` (CPU + GPU), and the speedups of the seed's Eq. 6
// (variational / cuda) and Eq. 7 (variational / state only, the ceiling).
//
// Usage: sens_table45 [--csv FILE] [--days 4.25,17,...] [--repeat N] [--no-cuda] [--no-sweep]
// Times are wall-clock medians of N runs (sens::propagate's Result::seconds) after a warm-up run
// of each backend (NVRTC compile or cache load, module load, buffer allocation stay out).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sens/backends/cuda.hpp>
#include <sens/backends/parallel.hpp>
#include <sens/backends/variational.hpp>
#include <sens/compare.hpp>
#include <sens/elements.hpp>
#include <sens/engine.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <string>
#include <vector>

namespace {

struct Timed {
  double seconds = NAN;
  sens::Result result;
  std::string diag;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

Timed time_it(const sens::Dynamics& d, const sens::SensitivityBackend& b, sens::Problem p, int repeat) {
  Timed t;
  std::vector<double> s;
  for (int k = 0; k < repeat; ++k) {
    t.result = sens::propagate(d, b, p);
    s.push_back(t.result.seconds);
  }
  t.seconds = median(s);
  for (const auto& x : t.result.diagnostics) t.diag += x;
  return t;
}

// Max |a - b| / max |b| (sens validate's metric; NaN when a difference is NaN).
double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  return sens::max_relative_difference(a, b);
}

double field(const std::string& diag, const std::string& key) {
  const auto pos = diag.find(key);
  return pos == std::string::npos ? NAN : std::atof(diag.c_str() + pos + key.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv = "table45.csv";
  std::vector<double> days = {4.25, 17, 25, 68, 100, 136, 200};
  int repeat = 3;
  bool with_cuda = true, sweep = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--csv" && i + 1 < argc)
      csv = argv[++i];
    else if (a == "--repeat" && i + 1 < argc)
      repeat = std::atoi(argv[++i]);
    else if (a == "--no-cuda")
      with_cuda = false;
    else if (a == "--no-sweep")
      sweep = false;
    else if (a == "--days" && i + 1 < argc) {
      days.clear();
      std::string s = argv[++i];
      for (std::size_t b = 0; b <= s.size();) {
        const auto c = s.find(',', b);
        days.push_back(std::atof(s.substr(b, c - b).c_str()));
        if (c == std::string::npos) break;
        b = c + 1;
      }
    }
  }
  const sens::Dynamics& model = sens_in_tree::model("two_body");
  constexpr double deg = 3.14159265358979323846 / 180.0;
  const auto x0 = sens::elements_to_cartesian({8300.0, 0.49, 35 * deg, 20 * deg, 9 * deg, 0.0}, 398600.4418);
  const auto var_owner = sens::backends::variational::create();
  const sens::SensitivityBackend& var = *var_owner;
  const auto par_owner = sens::backends::parallel::create();
  const sens::SensitivityBackend& par = *par_owner;
  const auto cuda_owner = sens::backends::cuda::create();
  const sens::SensitivityBackend& cuda = *cuda_owner;
  std::string why;
  if (with_cuda && !sens::backends::cuda::device_available(&why)) {
    std::fprintf(stderr, "sens_table45: no GPU (%s); the cuda columns are left empty\n", why.c_str());
    with_cuda = false;
  }
  auto problem = [&](double tof_days, int order) {
    sens::Problem p;
    p.x0.assign(x0.begin(), x0.end());
    p.tf = tof_days * 86400.0;
    p.order = order;
    p.integrator.rtol = p.integrator.atol = 1e-14;
    return p;
  };
  // variational on its fast path (rhs=directional), the seed's CPU reference as the tables time it.
  auto directional = [](sens::Problem p) {
    p.options = {{"rhs", "directional"}};
    return p;
  };
  // Warm-up: module compile / cache load, buffers, threads.
  for (int order : {1, 2}) {
    (void)sens::propagate(model, par, problem(0.5, order));
    if (with_cuda) (void)sens::propagate(model, cuda, problem(0.5, order));
  }

  std::ofstream out(csv);
  out << "tof_days,steps,state_s,stm_variational_s,stm_parallel_s,stm_cuda_s,stt_variational_s,stt_parallel_s,stt_cuda_"
         "s,"
         "stm_cuda_over_state,stt_cuda_over_state,stm_parallel_over_state,stt_parallel_over_state,"
         "eq6_stm_cuda,eq7_stm,eq6_stt_cuda,eq7_stt,eq6_stm_parallel,eq6_stt_parallel,"
         "stm_cuda_gpu_ms,stm_cuda_tail_ms,stt_cuda_gpu_ms,stt_cuda_tail_ms,stm_err_cuda,stt_err_cuda,stm_err_parallel,"
         "stt_err_parallel,"
         "stm_parallel_tree_s,stt_parallel_tree_s,stm_cuda_tree_s,stt_cuda_tree_s,stm_err_cuda_tree,stt_err_cuda_tree,"
         "stm_cuda_tree_tail_ms,stt_cuda_tree_tail_ms,stm_cuda_over_state_min,stt_cuda_over_state_min,stm_parallel_"
         "over_state_min,"
         "stt_parallel_over_state_min\n";
  // Ratios to state-only: medians of paired runs (cSTM/s ...), then ratios of minima (min: ...).
  std::printf("%7s %7s | %7s | %7s %7s %7s | %7s %7s %7s | %6s %6s %6s | min: %5s %5s %5s | %6s %6s | %6s %6s\n",
              "TOF[d]", "steps", "state", "STM var", "STM par", "STM cud", "STT var", "STT par", "STT cud", "cSTM/s",
              "cSTT/s", "pSTT/s", "cSTM", "cSTT", "pSTT", "ptSTT/", "ctSTT/", "Eq6 1", "Eq6 2");
  for (double d : days) {
    const int rep_var = d >= 60 ? 1 : repeat;
    const Timed st = time_it(model, var, problem(d, 0), repeat + 2);
    const Timed v1 = time_it(model, var, directional(problem(d, 1)), rep_var);
    const Timed p1 = time_it(model, par, problem(d, 1), repeat);
    const Timed v2 = time_it(model, var, directional(problem(d, 2)), rep_var);
    const Timed p2 = time_it(model, par, problem(d, 2), repeat);
    auto with = [&](sens::Problem q, const char* reduce) {
      q.options = {{"reduce", reduce}};
      return q;
    };
    const Timed p1t = time_it(model, par, with(problem(d, 1), "tree"), repeat);
    const Timed p2t = time_it(model, par, with(problem(d, 2), "tree"), repeat);
    Timed c1, c2, c1t, c2t;
    if (with_cuda) {
      c1 = time_it(model, cuda, problem(d, 1), repeat + 2);
      c2 = time_it(model, cuda, problem(d, 2), repeat + 2);
      c1t = time_it(model, cuda, with(problem(d, 1), "tree"), repeat);
      c2t = time_it(model, cuda, with(problem(d, 2), "tree"), repeat);
    }
    const double s = st.seconds;
    // The ratios to state-only are medians of paired runs (state-only, then the backend, again and
    // again), so that the machine's drift between the two measurements cancels; beside them the
    // ratio of the two minima over the same runs, the estimate least moved by interference from
    // the rest of a shared machine (run 5 saw state-only times scatter by 10 %).
    struct Ratio {
      double median = NAN, of_minima = NAN;
    };
    auto paired = [&](const sens::SensitivityBackend& b, const sens::Problem& q) {
      std::vector<double> r;
      double min_state = INFINITY, min_b = INFINITY;
      const int reps = d <= 25 ? 15 : 7;
      for (int k = 0; k < reps; ++k) {
        const double a = sens::propagate(model, var, problem(d, 0)).seconds;
        const double t = sens::propagate(model, b, q).seconds;
        r.push_back(t / a);
        min_state = std::min(min_state, a);
        min_b = std::min(min_b, t);
      }
      return Ratio{median(r), min_b / min_state};
    };
    const Ratio c1r = with_cuda ? paired(cuda, problem(d, 1)) : Ratio{},
                c2r = with_cuda ? paired(cuda, problem(d, 2)) : Ratio{};
    const Ratio p1r = paired(par, problem(d, 1)), p2r = paired(par, problem(d, 2));
    const double rc1 = c1r.median, rc2 = c2r.median, rp1 = p1r.median, rp2 = p2r.median;
    out << fmt::format(
        "{},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.4f},{:.4f},{:.4f},{:.4f},{:.3f},{:.3f},{:.3f},{:.3f}"
        ",{:.3f},{:.3f},"
        "{:.3f},{:.3f},{:.3f},{:.3f},{:.3e},{:.3e},{:.3e},{:.3e},{:.6f},{:.6f},{:.6f},{:.6f},{:.3e},{:.3e},{:.3f},{:."
        "3f},"
        "{:.4f},{:.4f},{:.4f},{:.4f}\n",
        d, st.result.steps, s, v1.seconds, p1.seconds, c1.seconds, v2.seconds, p2.seconds, c2.seconds, rc1, rc2, rp1,
        rp2, v1.seconds / c1.seconds, v1.seconds / s, v2.seconds / c2.seconds, v2.seconds / s, v1.seconds / p1.seconds,
        v2.seconds / p2.seconds, field(c1.diag, "GPU time "), field(c1.diag, "state integration "),
        field(c2.diag, "GPU time "), field(c2.diag, "state integration "),
        with_cuda ? rel_diff(c1.result.stm, v1.result.stm) : NAN,
        with_cuda ? rel_diff(c2.result.stt, v2.result.stt) : NAN, rel_diff(p1.result.stm, v1.result.stm),
        rel_diff(p2.result.stt, v2.result.stt), p1t.seconds, p2t.seconds, c1t.seconds, c2t.seconds,
        with_cuda ? rel_diff(c1t.result.stm, v1.result.stm) : NAN,
        with_cuda ? rel_diff(c2t.result.stt, v2.result.stt) : NAN, field(c1t.diag, "state integration "),
        field(c2t.diag, "state integration "), c1r.of_minima, c2r.of_minima, p1r.of_minima, p2r.of_minima);
    out.flush();
    std::printf(
        "%7.2f %7ld | %7.4f | %7.4f %7.4f %7.4f | %7.3f %7.4f %7.4f | %6.3f %6.3f %6.3f | min: %5.3f %5.3f %5.3f | "
        "%6.3f %6.3f | %6.2f %6.2f\n",
        d, st.result.steps, s, v1.seconds, p1.seconds, c1.seconds, v2.seconds, p2.seconds, c2.seconds, rc1, rc2, rp2,
        c1r.of_minima, c2r.of_minima, p2r.of_minima, p2t.seconds / s, c2t.seconds / s, v1.seconds / c1.seconds,
        v2.seconds / c2.seconds);
    std::fflush(stdout);
  }
  if (with_cuda && sweep) {
    for (double d : {17.0, 200.0})
      for (int order : {1, 2}) {
        const auto r = sens::propagate(model, cuda, problem(d, order));
        for (const auto& x : r.diagnostics) std::printf("diagnostics (%g d, order %d): %s\n", d, order, x.c_str());
      }
    // Where the tail goes as the options change (17 days, the shortest row with a target): the
    // ratio to state-only, the tail and the phase times from the diagnostics.
    const Timed st = time_it(model, var, problem(17, 0), repeat + 2);
    std::printf(
        "\nsweep at 17 d (state only %.4f s): order, options -> cuda / state, tail ms, GPU step / chunk / fold ms\n",
        st.seconds);
    const std::vector<std::vector<std::pair<std::string, std::string>>> sweeps = {{},
                                                                                  {{"nsub", "4096"}},
                                                                                  {{"nsub", "2048"}},
                                                                                  {{"nsub", "1024"}},
                                                                                  {{"nsub", "2048"}, {"block", "64"}},
                                                                                  {{"nsub", "2048"}, {"block", "32"}},
                                                                                  {{"chunk", "8"}},
                                                                                  {{"chunk", "32"}},
                                                                                  {{"reduce", "sequential"}},
                                                                                  {{"streams", "6"}, {"nsub", "2048"}},
                                                                                  {{"tail_nsub", "0"}},
                                                                                  {{"tail_nsub", "512"}},
                                                                                  {{"tail_nsub", "2048"}}};
    // parallel: how many threads pay off on this host (hardware threads may share cores with the
    // integrating thread).
    for (const char* th : {"4", "8", "12", "15", "16"}) {
      sens::Problem q = problem(17, 2);
      q.options["threads"] = th;
      const Timed t = time_it(model, par, q, repeat + 2);
      std::printf("  parallel order 2 threads=%-3s %.3f\n", th, t.seconds / st.seconds);
    }
    for (int order : {1, 2})
      for (const auto& o : sweeps) {
        sens::Problem q = problem(17, order);
        std::string label;
        for (const auto& [k, v] : o) {
          q.options[k] = v;
          label += k + "=" + v + " ";
        }
        const Timed t = time_it(model, cuda, q, repeat + 2);
        std::printf("  order %d %-28s %.3f  tail %7.3f  %s\n", order, label.empty() ? "(defaults)" : label.c_str(),
                    t.seconds / st.seconds, field(t.diag, "state integration "),
                    t.diag.substr(t.diag.find("GPU time")).c_str());
        std::fflush(stdout);
      }
  }
  return 0;
}
