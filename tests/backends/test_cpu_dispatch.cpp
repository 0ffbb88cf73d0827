// The per-CPU copies of the hot functions (SENS_HOST_CLONES, config.hpp) compute the same bits as
// a build without them. This binary runs the copy for the CPU it is on (AVX-512F, AVX2 or the
// baseline); the expected digests below were computed from the JSON that `sens propagate` printed
// in a build with SENS_CPU_DISPATCH=OFF (baseline x86-64 code only; commit ce96411, g++ 12),
// with the FNV-1a hash of the little-endian bytes of xf, then the STM, then the STT, each
// row-major, exactly as digest() below does. two_body uses only + - * / and sqrt, all correctly
// rounded, so the bits depend on the order of the operations alone, not on the compiler's libm.
//
// To recompute them: configure with -DSENS_CPU_DISPATCH=OFF, run
//   sens propagate --model two_body --backend B --order O
//     --elements a=8300,e=0.49,i=35,raan=20,argp=9,nu=0 --tof 86400 --json out.json
// and hash xf, stm, stt of out.json the same way.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "backend_cases.hpp"

namespace {

using namespace sens_test;

std::uint64_t digest(const sens::Result& r) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto add = [&](const std::vector<double>& v) {
    for (double x : v) {
      unsigned char b[sizeof(double)];
      std::memcpy(b, &x, sizeof b);
      for (unsigned char c : b) {
        h ^= c;
        h *= 0x100000001b3ULL;
      }
    }
  };
  add(r.xf);
  add(r.stm);
  add(r.stt);
  return h;
}

const char* cpu_copy() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx512f")) return "avx512f";
  if (__builtin_cpu_supports("avx2")) return "avx2";
#endif
  return "default";
}

struct Golden {
  const char* backend;
  int order;
  std::uint64_t digest;
};

TEST(CpuDispatch, PropagationsAreTheBitsOfTheBaselineBuild) {
#if defined(SENS_CPU_DISPATCH)
  std::printf("[cpu dispatch] on; this CPU runs the %s copies\n", cpu_copy());
#else
  std::printf("[cpu dispatch] off in this build (%s CPU)\n", cpu_copy());
#endif
  sens::Problem pb;
  // The seed orbit (a = 8300 km, e = 0.49, i = 35, RAAN = 20, argp = 9 deg, nu = 0) as
  // `sens propagate --elements` converts it: these decimals are the doubles it printed.
  pb.x0 = {3743.2239047020125, 1939.6660620355167, 379.8149115754318,
           -5.018966379543589, 8.371750742119564,  6.710410931265217};
  pb.t0 = 0.0;
  pb.tf = 86400.0;
  const std::vector<Golden> golden = {{"dual", 1, 0xe390bfe5203ce00eULL},
                                      {"hyperdual", 2, 0xf846b603ea2c0e1cULL},
                                      {"variational", 2, 0xf846b603ea2c0e1cULL}};
  const ModelCase mc = model_case("two_body");
  for (const Golden& g : golden) {
    pb.order = g.order;
    const sens::Result r = run_problem(mc, g.backend, {}, pb);
    ASSERT_TRUE(r.ok()) << g.backend << ": " << r.message;
    EXPECT_EQ(r.steps, 1643) << g.backend;
    ASSERT_EQ(r.xf.size() + r.stm.size() + r.stt.size(), g.order == 2 ? 258u : 42u) << g.backend;
    EXPECT_EQ(digest(r), g.digest) << g.backend << " order " << g.order << " on the " << cpu_copy()
                                   << " copies: not the bits of the baseline build (xf[0] = " << r.xf[0] << ")";
  }
}

}  // namespace
