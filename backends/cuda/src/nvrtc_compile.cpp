#include "nvrtc_compile.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <nvrtc.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sens/error.hpp>
#include <sens/integrator/methods.hpp>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "cuda_error.hpp"
#include "embedded.hpp"
#include "step_args.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

namespace {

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

// The NVRTC program, destroyed on every path.
class Program {
 public:
  Program(const std::string& source, const std::vector<const char*>& names, const std::vector<const char*>& texts) {
    check_nvrtc(nvrtcCreateProgram(&m_prog, source.c_str(), "sens_cuda_kernels.cu", static_cast<int>(names.size()),
                                   texts.data(), names.data()),
                "nvrtcCreateProgram");
  }
  ~Program() { (void)nvrtcDestroyProgram(&m_prog); }
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  [[nodiscard]] nvrtcProgram get() const { return m_prog; }

 private:
  nvrtcProgram m_prog = nullptr;
};

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  std::ostringstream ss;
  ss << in.rdbuf();
  return in.bad() ? std::string() : ss.str();
}

// Writes `data` to dir/name through a unique temporary file in dir, renamed over the name once it
// is completely written (readers see the old file, the new one or none, never a partial one).
// Returns what went wrong, or an empty string.
std::string write_atomically(const std::filesystem::path& dir, const std::string& name, const std::string& data) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return fmt::format("cannot create {}: {}", dir.string(), ec.message());
  std::string tmp = (dir / (name + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) return fmt::format("cannot create a temporary file in {}: {}", dir.string(), std::strerror(errno));
  std::string error;
  for (std::size_t done = 0; done < data.size() && error.empty();) {
    const ssize_t w = ::write(fd, data.data() + done, data.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0)
      error = fmt::format("writing {} failed: {}", tmp, std::strerror(errno));
    else
      done += static_cast<std::size_t>(w);
  }
  if (::close(fd) != 0 && error.empty()) error = fmt::format("closing {} failed: {}", tmp, std::strerror(errno));
  if (error.empty()) {
    std::filesystem::rename(tmp, dir / name, ec);
    if (ec) error = fmt::format("renaming {} failed: {}", tmp, ec.message());
  }
  if (!error.empty()) std::filesystem::remove(tmp, ec);
  return error;
}

}  // namespace

void check_width(const Dynamics& d) {
  const int w = d.state_dim() + d.control_dim();
  if (w < 1 || w > SENS_MAX_WIDTH)
    throw Error(ErrorKind::unsupported,
                fmt::format("backend 'cuda': state plus control dimension must be in the [1, {}] range, but model '{}' "
                            "has {}: the GPU kernels take at most SENS_MAX_WIDTH = {} derivative directions (backend "
                            "'parallel' takes any width)",
                            SENS_MAX_WIDTH, d.name(), w, SENS_MAX_WIDTH));
}

std::string generate_source(const Dynamics& d, int order, Kernels kernels, Method method) {
  check_width(d);
  if (d.device_source().empty() || d.device_type_name().empty())
    throw Error(ErrorKind::unsupported,
                fmt::format("backend 'cuda': model '{}' ships no device source (Dynamics::device_source() is empty), "
                            "so its kernels cannot be compiled with NVRTC",
                            d.name()));
  if (d.parameter_specs().size() > static_cast<std::size_t>(cuda_kernels::max_params))
    throw Error(ErrorKind::unsupported,
                fmt::format("backend 'cuda': model '{}' has {} parameters; at most {} are supported", d.name(),
                            d.parameter_specs().size(), cuda_kernels::max_params));
  if (!is_valid(method))
    throw Error(ErrorKind::invalid_input, fmt::format("backend 'cuda': unknown integration method {} (valid: {})",
                                                      static_cast<int>(method), method_names_text()));
  const bool batch = kernels != Kernels::step_maps;
  return fmt::format(
      "// sens cuda {} for model {} (order {}, method {}), generated by backends/cuda/src/nvrtc_compile.cpp\n"
      "#define SENS_CUDA_ORDER {}\n#define SENS_CUDA_N {}\n#define SENS_CUDA_W {}\n#define SENS_CUDA_METHOD {}\n{}"
      "#include \"sens_model.hpp\"\nusing SensModel = {};\n#include <sens/cuda/{}>\n",
      kernels == Kernels::batch_group    ? "group batch kernel"
      : kernels == Kernels::batch_thread ? "thread batch kernel"
                                         : "kernels",
      d.name(), order, to_string(method), order, d.state_dim(), d.state_dim() + d.control_dim(),
      static_cast<int>(method),
      batch ? fmt::format("#define SENS_CUDA_BATCH_GROUP {}\n", kernels == Kernels::batch_group ? 1 : 0) : "",
      d.device_type_name(), batch ? "batch.cuh" : "step_maps.cuh");
}

Compiled compile(const Dynamics& d, int order, int arch, bool verbose, bool read_cache, Kernels kernels,
                 Method method) {
  const std::string source = generate_source(d, order, kernels, method);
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
  const std::string file_name = out.key + ".cubin";
  const bool cached = !verbose && !dir.empty();
  if (cached && read_cache) {
    out.cubin = read_file(dir / file_name);
    if (!out.cubin.empty()) {
      out.from_cache = true;
      return out;
    }
  }

  const Program prog(source, names, texts);
  std::vector<const char*> opts;
  for (const auto& o : options) opts.push_back(o.c_str());
  const nvrtcResult res = nvrtcCompileProgram(prog.get(), static_cast<int>(opts.size()), opts.data());
  std::size_t log_size = 0;
  check_nvrtc(nvrtcGetProgramLogSize(prog.get(), &log_size), "nvrtcGetProgramLogSize");
  out.log.assign(log_size, '\0');
  if (log_size > 0) check_nvrtc(nvrtcGetProgramLog(prog.get(), out.log.data()), "nvrtcGetProgramLog");
  while (!out.log.empty() && (out.log.back() == '\0' || out.log.back() == '\n')) out.log.pop_back();
  if (res != NVRTC_SUCCESS) {
    std::string opt_text;
    for (const auto& o : options) opt_text += " " + o;
    throw Error(
        ErrorKind::device,
        fmt::format("cuda: NVRTC could not compile the kernels of model '{}' (type {}, order {}; options{}): {}\n"
                    "--- NVRTC log ---\n{}\n--- generated source ---\n{}",
                    d.name(), d.device_type_name(), order, opt_text, nvrtcGetErrorString(res), out.log, source));
  }
  std::size_t cubin_size = 0;
  check_nvrtc(nvrtcGetCUBINSize(prog.get(), &cubin_size), "nvrtcGetCUBINSize");
  out.cubin.assign(cubin_size, '\0');
  check_nvrtc(nvrtcGetCUBIN(prog.get(), out.cubin.data()), "nvrtcGetCUBIN");

  if (cached) out.cache_note = write_atomically(dir, file_name, out.cubin);
  return out;
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
