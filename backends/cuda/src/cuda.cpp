// sens backend `cuda`: host side. The only file that includes the CUDA runtime and NVRTC.
//
// The CUDA runtime is linked statically (cudart_static) and loads the driver lazily, so this
// plugin loads on a machine without a GPU or driver and propagate() says so with an
// Error(device); libcuda is never linked directly. Every CUDA and NVRTC status is checked and
// turned into a sens::Error naming the call; nothing here exits.
#include <cuda_runtime_api.h>
#include <fmt/format.h>
#include <nvrtc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sens/backend_support.hpp>
#include <sens/backends/cuda.hpp>
#include <sens/backends/stepwise_host.hpp>
#include <sens/error.hpp>
#include <sens/integrator/rk87.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "embedded.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

namespace {

constexpr int max_params = 32;  // SENS_CUDA_MAX_PARAMS of the kernels

// Same layout as SensStepArgs in kernels/step_maps.cuh.
struct StepArgs {
  long long count;
  const double* records;
  double* maps;
  double* x_next;
  double p[max_params];
  double u[SENS_MAX_WIDTH];
};

[[noreturn]] void fail(cudaError_t e, const std::string& what) {
  throw Error(ErrorKind::device,
              fmt::format("cuda: {} failed: {} ({})", what, cudaGetErrorName(e), cudaGetErrorString(e)));
}
void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) fail(e, what);
}
void check_nvrtc(nvrtcResult r, const char* what) {
  if (r != NVRTC_SUCCESS)
    throw Error(ErrorKind::device, fmt::format("cuda: NVRTC {} failed: {}", what, nvrtcGetErrorString(r)));
}

std::string no_device_message(cudaError_t e, int count, int device) {
  if (e != cudaSuccess)
    return fmt::format("no CUDA device or driver is usable (cudaGetDeviceCount: {}: {})", cudaGetErrorName(e),
                       cudaGetErrorString(e));
  if (count == 0) return "no CUDA device is present (cudaGetDeviceCount found 0 devices)";
  return fmt::format("no CUDA device with index {} (option device); {} device(s) present, indices 0..{}", device, count,
                     count - 1);
}

// ---- buffers -------------------------------------------------------------------------------

double* device_alloc(std::size_t bytes, const char* what) {
  void* p = nullptr;
  const cudaError_t e = cudaMalloc(&p, bytes);
  if (e == cudaErrorMemoryAllocation) {
    (void)cudaGetLastError();
    std::size_t free_b = 0, total_b = 0;
    (void)cudaMemGetInfo(&free_b, &total_b);
    throw Error(ErrorKind::device, fmt::format("cuda: out of device memory: cudaMalloc of {} bytes for {} failed "
                                               "({} bytes free of {}); try a smaller nsub or fewer streams",
                                               bytes, what, free_b, total_b));
  }
  check(e, "cudaMalloc");
  return static_cast<double*>(p);
}

double* host_alloc(std::size_t bytes, const char* what) {
  void* p = nullptr;
  const cudaError_t e = cudaHostAlloc(&p, bytes, cudaHostAllocDefault);
  if (e == cudaErrorMemoryAllocation) {
    (void)cudaGetLastError();
    throw Error(ErrorKind::device,
                fmt::format("cuda: out of pinned host memory: cudaHostAlloc of {} bytes for {} failed", bytes, what));
  }
  check(e, "cudaHostAlloc");
  return static_cast<double*>(p);
}

// A device buffer that grows (never shrinks) as needed.
struct DeviceBuffer {
  double* ptr = nullptr;
  std::size_t bytes = 0;
  double* ensure(std::size_t need, const char* what) {
    if (need > bytes) {
      if (ptr) check(cudaFree(ptr), "cudaFree");
      ptr = nullptr;
      bytes = 0;
      ptr = device_alloc(need, what);
      bytes = need;
    }
    return ptr;
  }
};
struct HostBuffer {
  double* ptr = nullptr;
  std::size_t bytes = 0;
  double* ensure(std::size_t need, const char* what) {
    if (need > bytes) {
      if (ptr) check(cudaFreeHost(ptr), "cudaFreeHost");
      ptr = nullptr;
      bytes = 0;
      ptr = host_alloc(need, what);
      bytes = need;
    }
    return ptr;
  }
};

// The timing events of one sub-trajectory's launch (read after the integration).
struct LaunchEvents {
  cudaEvent_t start = nullptr, after_step = nullptr, after_chunks = nullptr, stop = nullptr;
};

// One stream's worth of a sub-trajectory in flight.
struct Slot {
  cudaStream_t stream = nullptr;
  cudaEvent_t copied = nullptr;  // the records are on the device: h_rec may be refilled
  HostBuffer h_rec, h_out;
  DeviceBuffer d_rec, d_maps, d_a, d_b;
  long sub = -1;  // sub-trajectory index in flight, -1 if none
};

// ---- NVRTC ---------------------------------------------------------------------------------

std::uint64_t fnv1a(std::uint64_t h, std::string_view s) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  h ^= 0xff;  // separator
  h *= 1099511628211ull;
  return h;
}

std::filesystem::path cache_dir() {
  if (const char* s = std::getenv("SENS_CACHE_DIR"); s && *s) return std::filesystem::path(s) / "cuda";
  if (const char* s = std::getenv("XDG_CACHE_HOME"); s && *s) return std::filesystem::path(s) / "sens" / "cuda";
  if (const char* s = std::getenv("HOME"); s && *s) return std::filesystem::path(s) / ".cache" / "sens" / "cuda";
  return {};
}

std::string generate_source(const Dynamics& d, int order) {
  if (d.device_source().empty() || d.device_type_name().empty())
    throw Error(ErrorKind::unsupported,
                fmt::format("backend 'cuda': model '{}' ships no device source (Dynamics::device_source() is empty), "
                            "so its kernels cannot be compiled with NVRTC",
                            d.name()));
  if (d.parameter_specs().size() > static_cast<std::size_t>(max_params))
    throw Error(ErrorKind::unsupported,
                fmt::format("backend 'cuda': model '{}' has {} parameters; at most {} are supported", d.name(),
                            d.parameter_specs().size(), max_params));
  return fmt::format(
      "// sens cuda kernels for model {} (order {}), generated by backends/cuda/src/cuda.cpp\n"
      "#define SENS_CUDA_ORDER {}\n#define SENS_CUDA_N {}\n#define SENS_CUDA_W {}\n#define SENS_CUDA_MAX_PARAMS {}\n"
      "#include \"sens_model.hpp\"\nusing SensModel = {};\n#include <sens/cuda/step_maps.cuh>\n",
      d.name(), order, order, d.state_dim(), d.state_dim() + d.control_dim(), max_params, d.device_type_name());
}

struct Compiled {
  std::string cubin;
  std::string log;
  std::string key;
  bool from_cache = false;
};

// Compiles (or reads from the on-disk cache) the kernels of a model for sm_<arch>.
Compiled compile(const Dynamics& d, int order, int arch, bool verbose) {
  const std::string source = generate_source(d, order);
  std::vector<std::string> options = {"--std=c++17", "--fmad=false", fmt::format("--gpu-architecture=sm_{}", arch)};
  if (verbose) options.push_back("--ptxas-options=-v");
  int vmaj = 0, vmin = 0;
  check_nvrtc(nvrtcVersion(&vmaj, &vmin), "nvrtcVersion");

  std::vector<const char*> names, texts;
  for (int i = 0; i < sens_cuda_header_count; ++i) {
    names.push_back(sens_cuda_headers[i].name);
    texts.push_back(sens_cuda_headers[i].text);
  }
  const std::string model_text(d.device_source());
  names.push_back("sens_model.hpp");
  texts.push_back(model_text.c_str());

  std::uint64_t h = 14695981039346656037ull;
  h = fnv1a(h, fmt::format("sens-cuda-kernels-1 nvrtc {}.{}", vmaj, vmin));
  for (const auto& o : options) h = fnv1a(h, o);
  h = fnv1a(h, source);
  for (std::size_t i = 0; i < names.size(); ++i) {
    h = fnv1a(h, names[i]);
    h = fnv1a(h, texts[i]);
  }
  Compiled out;
  out.key = fmt::format("{:016x}", h);

  const std::filesystem::path dir = cache_dir();
  const std::filesystem::path file = dir.empty() ? std::filesystem::path{} : dir / (out.key + ".cubin");
  if (!verbose && !file.empty()) {
    std::ifstream in(file, std::ios::binary);
    if (in) {
      std::ostringstream ss;
      ss << in.rdbuf();
      out.cubin = ss.str();
      if (!out.cubin.empty()) {
        out.from_cache = true;
        return out;
      }
    }
  }

  nvrtcProgram prog = nullptr;
  check_nvrtc(nvrtcCreateProgram(&prog, source.c_str(), "sens_cuda_kernels.cu", static_cast<int>(names.size()),
                                 texts.data(), names.data()),
              "nvrtcCreateProgram");
  std::vector<const char*> opts;
  for (const auto& o : options) opts.push_back(o.c_str());
  const nvrtcResult res = nvrtcCompileProgram(prog, static_cast<int>(opts.size()), opts.data());
  std::size_t log_size = 0;
  nvrtcGetProgramLogSize(prog, &log_size);
  out.log.assign(log_size, '\0');
  if (log_size > 0) nvrtcGetProgramLog(prog, out.log.data());
  while (!out.log.empty() && (out.log.back() == '\0' || out.log.back() == '\n')) out.log.pop_back();
  if (res != NVRTC_SUCCESS) {
    nvrtcDestroyProgram(&prog);
    std::string opt_text;
    for (const auto& o : options) opt_text += " " + o;
    throw Error(
        ErrorKind::device,
        fmt::format("cuda: NVRTC could not compile the kernels of model '{}' (type {}, order {}; options{}): {}\n"
                    "--- NVRTC log ---\n{}\n--- generated source ---\n{}",
                    d.name(), d.device_type_name(), order, opt_text, nvrtcGetErrorString(res), out.log, source));
  }
  std::size_t cubin_size = 0;
  check_nvrtc(nvrtcGetCUBINSize(prog, &cubin_size), "nvrtcGetCUBINSize");
  out.cubin.assign(cubin_size, '\0');
  check_nvrtc(nvrtcGetCUBIN(prog, out.cubin.data()), "nvrtcGetCUBIN");
  nvrtcDestroyProgram(&prog);

  if (!verbose && !file.empty()) {  // best effort: a cache that cannot be written is skipped
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const std::filesystem::path tmp = dir / (out.key + ".cubin.tmp" + std::to_string(::getpid()));
    {
      std::ofstream o(tmp, std::ios::binary);
      o.write(out.cubin.data(), static_cast<std::streamsize>(out.cubin.size()));
    }
    std::filesystem::rename(tmp, file, ec);
    if (ec) std::filesystem::remove(tmp, ec);
  }
  return out;
}

// ---- per-device state (process-wide; never destroyed, so no CUDA call runs at exit) ---------

struct Module {
  cudaLibrary_t library = nullptr;
  cudaKernel_t step = nullptr, reduce = nullptr, chunks = nullptr, fold = nullptr;
  double compile_seconds = 0.0;
  bool from_cache = false;
};

struct DeviceState {
  int index = 0;
  int arch = 0;
  int sms = 1;  // streaming multiprocessors
  std::string name;
  std::mutex mutex;  // one propagation at a time per device
  std::map<std::string, Module> modules;
  std::vector<std::unique_ptr<Slot>> slots;
  DeviceBuffer acc;                 // running product of the sequential fold
  cudaEvent_t fold_done = nullptr;  // orders the folds of consecutive sub-trajectories

  Module& module(const Dynamics& d, int order) {
    const auto t0 = std::chrono::steady_clock::now();
    // The in-memory key: the source text and type identify the model (parameters are arguments).
    std::string mkey = fmt::format("{}|{}|{}|", order, d.device_type_name(), d.state_dim() + d.control_dim());
    mkey += d.device_source();
    auto it = modules.find(mkey);
    if (it != modules.end()) return it->second;
    Compiled c = compile(d, order, arch, false);
    Module m;
    check(cudaLibraryLoadData(&m.library, c.cubin.data(), nullptr, nullptr, 0, nullptr, nullptr, 0),
          "cudaLibraryLoadData");
    check(cudaLibraryGetKernel(&m.step, m.library, "sens_step_maps"), "cudaLibraryGetKernel(sens_step_maps)");
    check(cudaLibraryGetKernel(&m.reduce, m.library, "sens_reduce"), "cudaLibraryGetKernel(sens_reduce)");
    check(cudaLibraryGetKernel(&m.chunks, m.library, "sens_chunks"), "cudaLibraryGetKernel(sens_chunks)");
    check(cudaLibraryGetKernel(&m.fold, m.library, "sens_fold"), "cudaLibraryGetKernel(sens_fold)");
    m.compile_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    m.from_cache = c.from_cache;
    return modules.emplace(std::move(mkey), m).first->second;
  }

  std::vector<LaunchEvents> events;  // one set per launch of a propagation, reused by the next

  LaunchEvents& launch_events(std::size_t k) {
    while (events.size() <= k) {
      LaunchEvents e;
      for (cudaEvent_t* x : {&e.start, &e.after_step, &e.after_chunks, &e.stop})
        check(cudaEventCreate(x), "cudaEventCreate");
      events.push_back(e);
    }
    return events[k];
  }

  Slot& slot(int k) {
    while (static_cast<int>(slots.size()) <= k) {
      auto s = std::make_unique<Slot>();
      check(cudaStreamCreateWithFlags(&s->stream, cudaStreamNonBlocking), "cudaStreamCreate");
      check(cudaEventCreateWithFlags(&s->copied, cudaEventDisableTiming), "cudaEventCreate");
      slots.push_back(std::move(s));
    }
    return *slots[static_cast<std::size_t>(k)];
  }
};

DeviceState& device_state(int device) {
  static std::mutex registry_mutex;
  static auto* states = new std::map<int, DeviceState*>();
  std::lock_guard<std::mutex> lock(registry_mutex);
  auto it = states->find(device);
  if (it != states->end()) return *it->second;
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0 || device >= count) {
    (void)cudaGetLastError();
    throw Error(ErrorKind::device, "backend 'cuda': " + no_device_message(e, count, device));
  }
  check(cudaSetDevice(device), "cudaSetDevice");
  cudaDeviceProp prop{};
  check(cudaGetDeviceProperties(&prop, device), "cudaGetDeviceProperties");
  auto* s = new DeviceState();
  s->index = device;
  s->arch = prop.major * 10 + prop.minor;
  s->sms = std::max(1, prop.multiProcessorCount);
  s->name = prop.name;
  states->emplace(device, s);
  return *s;
}

enum class Reduce { chunked, sequential, tree };

// Threads of a cooperative fold block (sens_chunks, sens_fold): one per map entry up to 256.
unsigned fold_threads(int ms) { return static_cast<unsigned>(((ms > 256 ? 256 : ms) + 31) / 32 * 32); }

// Launches, on s.stream, the copy of `count` records to the device, the step-map kernel and the
// reduction of reduce: chunked = chunk kernel, then the fold of the chunk maps into acc after the
// previous sub-trajectory's fold (event fold_done); sequential = the fold of the per-step maps;
// tree = the in-block tree levels and the copy of the one resulting map back to s.h_out.
void launch_sub(const Module& mod, Slot& s, const LaunchEvents& ev, StepArgs args, long count, int n, int ms, int block,
                int sms, Reduce reduce, int chunk, double* acc, cudaEvent_t fold_done) {
  check(cudaEventRecord(ev.start, s.stream), "cudaEventRecord");
  const std::size_t rec_bytes = static_cast<std::size_t>(count) * (n + 2) * sizeof(double);
  check(cudaMemcpyAsync(s.d_rec.ptr, s.h_rec.ptr, rec_bytes, cudaMemcpyHostToDevice, s.stream),
        "cudaMemcpyAsync (records to device)");
  check(cudaEventRecord(s.copied, s.stream), "cudaEventRecord");
  args.count = count;
  args.records = s.d_rec.ptr;
  args.maps = s.d_maps.ptr;
  void* step_params[] = {&args};
  // One thread per step is latency-bound (docs/gpu.md): spread a sub-trajectory over all SMs with
  // blocks smaller than `block` when it has fewer than block * SMs steps.
  const long spread = (count + sms - 1) / sms;
  const int step_block = static_cast<int>(std::min<long>(block, std::max<long>(32, (spread + 31) / 32 * 32)));
  const unsigned grid = static_cast<unsigned>((count + step_block - 1) / step_block);
  check(cudaLaunchKernel(reinterpret_cast<const void*>(mod.step), dim3(grid), dim3(static_cast<unsigned>(step_block)),
                         step_params, 0, s.stream),
        "cudaLaunchKernel(sens_step_maps)");
  check(cudaEventRecord(ev.after_step, s.stream), "cudaEventRecord");
  long long c = count;
  double* in = s.d_maps.ptr;
  double* out = s.d_a.ptr;
  if (reduce == Reduce::chunked) {  // one block per chunk of `chunk` steps, one thread per map entry
    void* chunk_params[] = {&c, &chunk, &in, &out};
    const long long nchunks = (c + chunk - 1) / chunk;
    check(cudaLaunchKernel(reinterpret_cast<const void*>(mod.chunks), dim3(static_cast<unsigned>(nchunks)),
                           dim3(fold_threads(ms)), chunk_params, 0, s.stream),
          "cudaLaunchKernel(sens_chunks)");
    c = nchunks;
    in = out;
  }
  check(cudaEventRecord(ev.after_chunks, s.stream), "cudaEventRecord");
  if (reduce != Reduce::tree) {  // fold into acc after the previous sub-trajectory's fold
    check(cudaStreamWaitEvent(s.stream, fold_done, 0), "cudaStreamWaitEvent");
    void* fold_params[] = {&c, &in, &acc};
    check(cudaLaunchKernel(reinterpret_cast<const void*>(mod.fold), dim3(1), dim3(fold_threads(ms)), fold_params, 0,
                           s.stream),
          "cudaLaunchKernel(sens_fold)");
    check(cudaEventRecord(fold_done, s.stream), "cudaEventRecord");
    check(cudaEventRecord(ev.stop, s.stream), "cudaEventRecord");
    check(cudaGetLastError(), "kernel launch");
    return;
  }
  while (c > 1) {
    const long long g = (c + block - 1) / block;
    void* red_params[] = {&c, &in, &out};
    check(cudaLaunchKernel(reinterpret_cast<const void*>(mod.reduce), dim3(static_cast<unsigned>(g)),
                           dim3(static_cast<unsigned>(block)), red_params, 0, s.stream),
          "cudaLaunchKernel(sens_reduce)");
    c = g;
    in = out;
    out = (out == s.d_a.ptr) ? s.d_b.ptr : s.d_a.ptr;
  }
  check(
      cudaMemcpyAsync(s.h_out.ptr, in, static_cast<std::size_t>(ms) * sizeof(double), cudaMemcpyDeviceToHost, s.stream),
      "cudaMemcpyAsync (map to host)");
  check(cudaEventRecord(ev.stop, s.stream), "cudaEventRecord");
  check(cudaGetLastError(), "kernel launch");
}

StepArgs make_args(const std::vector<double>& u, const std::vector<double>& p) {
  StepArgs a{};
  for (std::size_t i = 0; i < p.size() && i < static_cast<std::size_t>(max_params); ++i) a.p[i] = p[i];
  for (std::size_t i = 0; i < u.size() && i < static_cast<std::size_t>(SENS_MAX_WIDTH); ++i) a.u[i] = u[i];
  return a;
}

void check_width(const Dynamics& d) {
  const int w = d.state_dim() + d.control_dim();
  if (w < 1 || w > SENS_MAX_WIDTH)
    throw Error(
        ErrorKind::unsupported,
        fmt::format("backend 'cuda': state plus control dimension must be in the [1, {}] range, but model '{}' has {}",
                    SENS_MAX_WIDTH, d.name(), w));
}

std::vector<OptionSpec> cuda_options() {
  return {{"nsub", "0",
           "steps per sub-trajectory (multiple of 16; 0: the seed's 30720/scale, 7680 for order 1, 15360 for order 2)"},
          {"block", "256",
           "threads per block of the step-map kernel (at most: fewer when a sub-trajectory has fewer than block x SMs "
           "steps, so "
           "that it spreads over every SM) and of the tree reduction (multiple of 32, <= 1024)"},
          {"streams", "3", "CUDA streams, i.e. sub-trajectories in flight (>= 1)"},
          {"tail_nsub", "1024",
           "steps per sub-trajectory once the rest of the trajectory would fit in one of nsub steps (a multiple of 16; "
           "0: off), "
           "so that little GPU work is left when the state integration ends"},
          {"reduce", "chunked",
           "chunked: each chunk of `chunk` steps folded in time order by one GPU block, then the chunk maps folded in "
           "time order "
           "(as accurate as sequential, docs/gpu.md); sequential: every per-step map folded in time order by one block "
           "(slow tail); "
           "tree: the seed's balanced in-block tree, then across blocks and sub-trajectories (~1e-9 after 100 "
           "revolutions)"},
          {"chunk", "16", "steps per chunk of reduce=chunked (>= 1)"},
          {"device", "0", "CUDA device index"}};
}

class Backend final : public SensitivityBackend {
 public:
  Backend() : SensitivityBackend({cuda::name, cuda::description, {1, 2}, true, cuda_options()}) {}
  Result run(const Dynamics& d, const Problem& p) const override;
};

Result Backend::run(const Dynamics& d, const Problem& p) const {
  const OptionValues opts(*this, p.options);
  if (p.order != 1 && p.order != 2)
    throw Error(ErrorKind::unsupported,
                fmt::format("backend 'cuda' computes orders 1 and 2, but order {} was requested", p.order));
  long nsub = opts.integer("nsub", 0, 1L << 26);
  if (nsub == 0) nsub = 30720 / (p.order == 1 ? 4 : 2);
  if (nsub % 16 != 0)
    throw Error(ErrorKind::invalid_input,
                fmt::format("backend 'cuda': option nsub must be a multiple of 16, but {} was given", nsub));
  const int block = static_cast<int>(opts.integer("block", 32, 1024));
  if (block % 32 != 0)
    throw Error(ErrorKind::invalid_input,
                fmt::format("backend 'cuda': option block must be a multiple of 32, but {} was given", block));
  const int streams = static_cast<int>(opts.integer("streams", 1, 32));
  const long tail_nsub = opts.integer("tail_nsub", 0, 1L << 26);
  if (tail_nsub % 16 != 0)
    throw Error(ErrorKind::invalid_input,
                fmt::format("backend 'cuda': option tail_nsub must be a multiple of 16, but {} was given", tail_nsub));
  const int device = static_cast<int>(opts.integer("device", 0, 1023));
  const std::string reduce_name = opts.choice("reduce", {"chunked", "sequential", "tree"});
  const Reduce reduce = reduce_name == "chunked"      ? Reduce::chunked
                        : reduce_name == "sequential" ? Reduce::sequential
                                                      : Reduce::tree;
  const int chunk = static_cast<int>(opts.integer("chunk", 1, 1L << 20));
  const bool folds = reduce != Reduce::tree;
  check_width(d);

  DeviceState& ds = device_state(device);
  std::lock_guard<std::mutex> lock(ds.mutex);
  check(cudaSetDevice(device), "cudaSetDevice");
  const Module& mod = ds.module(d, p.order);

  Result r = make_result(d, p);
  const int n = r.n, m = r.m, w = n + m;
  const int ms = sens::map_size(w, p.order);
  const std::size_t cap = static_cast<std::size_t>(nsub);
  const std::size_t level_maps =
      std::max((cap + block - 1) / block, (cap + chunk - 1) / static_cast<std::size_t>(chunk));
  for (int k = 0; k < streams; ++k) {
    Slot& s = ds.slot(k);
    s.sub = -1;
    s.h_rec.ensure(cap * (n + 2) * sizeof(double), "step records (pinned)");
    s.h_out.ensure(static_cast<std::size_t>(ms) * sizeof(double), "sub-trajectory map (pinned)");
    s.d_rec.ensure(cap * (n + 2) * sizeof(double), "step records");
    s.d_maps.ensure(cap * ms * sizeof(double), "per-step maps");
    s.d_a.ensure(level_maps * ms * sizeof(double), "reduction level");
    s.d_b.ensure(level_maps * ms * sizeof(double), "reduction level");
  }
  const StepArgs base_args = make_args(p.u, p.params);
  if (folds) {
    ds.acc.ensure(static_cast<std::size_t>(ms) * sizeof(double), "running product");
    if (ds.fold_done == nullptr)
      check(cudaEventCreateWithFlags(&ds.fold_done, cudaEventDisableTiming), "cudaEventCreate");
    Slot& s0 = ds.slot(0);
    check(cudaMemsetAsync(ds.acc.ptr, 0, static_cast<std::size_t>(ms) * sizeof(double), s0.stream),
          "cudaMemsetAsync");  // D = 0: identity
    check(cudaEventRecord(ds.fold_done, s0.stream), "cudaEventRecord");
  }

  std::vector<std::vector<double>> sub_maps;
  // Event-timed GPU phases summed over sub-trajectories (the fold's includes its wait for the
  // previous fold), and the host time the integrating thread spends launching and harvesting.
  double gpu_ms = 0.0, step_ms = 0.0, chunk_ms = 0.0, fold_ms = 0.0, host_ms = 0.0;
  auto elapsed = [](cudaEvent_t a, cudaEvent_t b) {
    float v = 0.0f;
    return cudaEventElapsedTime(&v, a, b) == cudaSuccess ? static_cast<double>(v) : 0.0;
  };
  // Frees a slot for the next sub-trajectory: with a fold, only its records need to be on the
  // device (later launches on its stream queue behind its kernels); the tree's map is read back.
  auto harvest = [&](Slot& s) {
    if (s.sub < 0) return;
    check(cudaEventSynchronize(s.copied), "cudaEventSynchronize (records to device)");
    if (!folds) {
      check(cudaEventSynchronize(ds.events[static_cast<std::size_t>(s.sub)].stop),
            "cudaEventSynchronize (sub-trajectory kernels)");
      if (static_cast<long>(sub_maps.size()) <= s.sub) sub_maps.resize(static_cast<std::size_t>(s.sub) + 1);
      sub_maps[static_cast<std::size_t>(s.sub)].assign(s.h_out.ptr, s.h_out.ptr + ms);
    }
    s.sub = -1;
  };

  int cur = 0;
  long filled = 0, subs = 0, recorded = 0;
  double* rec = ds.slot(0).h_rec.ptr;
  auto obs = [&](double tj, double hj, const double* xj, const double*) {
    double* q = rec + filled * (n + 2);
    q[0] = tj;
    q[1] = hj;
    for (int i = 0; i < n; ++i) q[2 + i] = xj[i];
    if (p.record_mesh) {
      r.mesh_t.push_back(tj);
      r.mesh_h.push_back(hj);
    }
    ++filled;
    ++recorded;
    // Near the end (the remaining steps, estimated from the mean step so far, would fit in one
    // sub-trajectory) hand off every tail_nsub steps instead: the work left after the integration
    // ends is then one short sub-trajectory's latency. Hand-offs stay at multiples of 16 steps, so
    // the chunks are the same as `parallel`'s.
    const bool tail = tail_nsub > 0 && tail_nsub < nsub &&
                      stepwise::fewer_steps_left_than(p.t0, p.tf, tj + hj, recorded, static_cast<double>(nsub));
    const long limit = tail ? tail_nsub : nsub;
    if (filled >= limit && filled % 16 == 0) {
      const auto h0 = std::chrono::steady_clock::now();
      Slot& s = ds.slot(cur);
      launch_sub(mod, s, ds.launch_events(static_cast<std::size_t>(subs)), base_args, filled, n, ms, block, ds.sms,
                 reduce, chunk, ds.acc.ptr, ds.fold_done);
      s.sub = subs++;
      cur = (cur + 1) % streams;
      Slot& next = ds.slot(cur);
      harvest(next);  // its previous sub-trajectory, long done in the normal case
      rec = next.h_rec.ptr;
      filled = 0;
      host_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - h0).count();
    }
  };
  BoundRhs<double> f{d, p.u.data(), p.params.data()};
  r.xf = p.x0;
  Rk87Workspace<double> ws(n);
  const IntegrationStats stats = rk87_integrate(f, n, n, p.t0, p.tf, r.xf.data(), p.integrator, ws, obs);
  const auto t_end = std::chrono::steady_clock::now();
  if (filled > 0) {
    Slot& s = ds.slot(cur);
    launch_sub(mod, s, ds.launch_events(static_cast<std::size_t>(subs)), base_args, filled, n, ms, block, ds.sms,
               reduce, chunk, ds.acc.ptr, ds.fold_done);
    s.sub = subs++;
  }
  for (int k = 0; k < streams; ++k) harvest(ds.slot(k));
  for (long k = 0; k < subs; ++k) {
    const LaunchEvents& ev = ds.events[static_cast<std::size_t>(k)];
    check(cudaEventSynchronize(ev.stop), "cudaEventSynchronize (sub-trajectory kernels)");
    gpu_ms += elapsed(ev.start, ev.stop);
    step_ms += elapsed(ev.start, ev.after_step);
    chunk_ms += elapsed(ev.after_step, ev.after_chunks);
    fold_ms += elapsed(ev.after_chunks, ev.stop);
  }
  require_success(cuda::name, stats, p);
  r.steps = stats.steps;
  r.rejected_steps = stats.rejected_steps;
  r.rhs_evaluations = stats.rhs_evaluations;
  r.rhs_evaluations += 13 * stats.steps;

  std::vector<double> map(static_cast<std::size_t>(ms), 0.0);  // D = 0: identity (no step)
  if (folds) {
    if (subs > 0) {
      check(cudaEventSynchronize(ds.fold_done), "cudaEventSynchronize (fold)");
      check(cudaMemcpy(map.data(), ds.acc.ptr, map.size() * sizeof(double), cudaMemcpyDeviceToHost),
            "cudaMemcpy (product to host)");
    }
  } else {
    stepwise::TreeReducer red(w, p.order);
    for (const auto& sm : sub_maps) red.push(sm.data());
    map = red.finish();
  }
  stepwise::extract_result(n, m, p.order, map.data(), r);
  const double tail_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_end).count();
  r.diagnostics.push_back(fmt::format(
      "cuda: device {} ({}, sm_{}), reduce {}, chunk {}, nsub {}, tail_nsub {}, block {}, streams {}, {} "
      "sub-trajectories, "
      "GPU time {:.3f} ms (step maps {:.3f}, chunks {:.3f}, fold incl. wait {:.3f}), host launch+harvest "
      "in the integration {:.3f} ms, tail after the state integration {:.3f} ms, module {} in {:.3f} s",
      device, ds.name, ds.arch, reduce_name, chunk, nsub, tail_nsub, block, streams, subs, gpu_ms, step_ms, chunk_ms,
      fold_ms, host_ms, tail_ms, mod.from_cache ? "from the disk cache" : "compiled", mod.compile_seconds));
  return r;
}

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

bool device_available(std::string* why, int device) {
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0 || device >= count) {
    (void)cudaGetLastError();
    if (why) *why = no_device_message(e, count, device);
    return false;
  }
  return true;
}

std::vector<double> device_step_maps(const Dynamics& d, int order, const std::vector<double>& records,
                                     const std::vector<double>& u, const std::vector<double>& params, int device,
                                     std::vector<double>* x_next) {
  check_width(d);
  DeviceState& ds = device_state(device);
  std::lock_guard<std::mutex> lock(ds.mutex);
  check(cudaSetDevice(device), "cudaSetDevice");
  const Module& mod = ds.module(d, order);
  const int n = d.state_dim(), w = n + d.control_dim();
  const int ms = sens::map_size(w, order);
  const long count = static_cast<long>(records.size()) / (n + 2);
  std::vector<double> maps(static_cast<std::size_t>(count) * ms);
  if (count == 0) return maps;
  DeviceBuffer rec, out, xn;
  rec.ensure(records.size() * sizeof(double), "step records");
  out.ensure(maps.size() * sizeof(double), "per-step maps");
  xn.ensure(static_cast<std::size_t>(count) * n * sizeof(double), "next states");
  StepArgs a = make_args(u, params);
  a.count = count;
  a.records = rec.ptr;
  a.maps = out.ptr;
  a.x_next = xn.ptr;
  check(cudaMemcpy(rec.ptr, records.data(), records.size() * sizeof(double), cudaMemcpyHostToDevice), "cudaMemcpy");
  void* kernel_args[] = {&a};
  check(cudaLaunchKernel(reinterpret_cast<const void*>(mod.step), dim3(static_cast<unsigned>((count + 127) / 128)),
                         dim3(128), kernel_args, 0, nullptr),
        "cudaLaunchKernel(sens_step_maps)");
  check(cudaDeviceSynchronize(), "sens_step_maps");
  check(cudaMemcpy(maps.data(), out.ptr, maps.size() * sizeof(double), cudaMemcpyDeviceToHost), "cudaMemcpy");
  if (x_next) {
    x_next->resize(static_cast<std::size_t>(count) * n);
    check(cudaMemcpy(x_next->data(), xn.ptr, x_next->size() * sizeof(double), cudaMemcpyDeviceToHost), "cudaMemcpy");
  }
  check(cudaFree(rec.ptr), "cudaFree");
  check(cudaFree(out.ptr), "cudaFree");
  check(cudaFree(xn.ptr), "cudaFree");
  return maps;
}

std::string kernel_source(const Dynamics& d, int order) { return generate_source(d, order); }

long compile_only(const Dynamics& d, int order, int arch, std::string* log, bool verbose) {
  check_width(d);
  Compiled c = compile(d, order, arch, verbose);
  if (log) *log = c.log;
  return static_cast<long>(c.cubin.size());
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
