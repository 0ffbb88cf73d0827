// sens: what a propagation is asked to do (Problem) and what it returns (Result).
#pragma once

#include <map>
#include <sens/config.hpp>
#include <sens/integrator/rk87.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE

struct Problem {
  std::vector<double> x0;  // initial state, Dynamics::state_dim() values
  std::vector<double> u;   // controls held constant over the propagation, control_dim() values
  double t0 = 0.0;
  double tf = 0.0;                             // tf < t0 propagates backwards; tf == t0 returns x0 and identities
  int order = 1;                               // 0: state only, 1: + STM (and dxf/du), 2: + STT
  IntegratorOptions integrator{};              // rtol = atol = 1e-14 by default (the seed's)
  std::map<std::string, std::string> options;  // backend options, KEY=VALUE as given
  bool record_mesh = false;                    // fill Result::mesh_t / mesh_h
};

struct Result {
  int n = 0;  // state dimension
  int m = 0;  // control dimension
  int order = 0;
  double t0 = 0.0, tf = 0.0;
  std::vector<double> xf;      // n
  std::vector<double> stm;     // n*n, row-major: stm[i*n + j] = d xf_i / d x0_j
  std::vector<double> stt;     // n*n*n: stt[i*n*n + j*n + k] = d2 xf_i / dx0_j dx0_k
  std::vector<double> dxf_du;  // n*m: dxf_du[i*m + j] = d xf_i / d u_j (order >= 1, m > 0)
  long steps = 0;
  long rejected_steps = 0;
  long rhs_evaluations = 0;            // evaluations of f in the backend's scalar type
  double seconds = 0.0;                // the propagation alone (filled by sens::propagate)
  std::vector<double> mesh_t, mesh_h;  // the accepted steps, when Problem::record_mesh
  std::vector<std::string> diagnostics;
};

SENS_END_NAMESPACE
