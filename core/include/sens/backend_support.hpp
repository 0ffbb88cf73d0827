// sens: small pieces every backend needs (result scaffolding, failure reporting, mesh recording).
// Backends only; models never include this.
#pragma once

#include <sens/dynamics.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/integrator/rk87.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE

// A Result with its shape filled in from the dynamics and the problem.
inline Result make_result(const Dynamics& d, const Problem& p) {
  Result r;
  r.n = d.state_dim();
  r.m = d.control_dim();
  r.order = p.order;
  r.t0 = p.t0;
  r.tf = p.tf;
  return r;
}

// Throws Error(integration) "<backend>: <what failed, where>" unless the integration succeeded.
inline void require_success(std::string_view backend, const IntegrationStats& s, const Problem& p) {
  if (s.status != IntegrationStatus::success) {
    throw Error(ErrorKind::integration, std::string(backend) + ": " + describe_failure(s, p.t0, p.tf));
  }
}

inline void add_stats(Result& r, const IntegrationStats& s) {
  r.steps = s.steps;
  r.rejected_steps = s.rejected_steps;
  r.rhs_evaluations += s.rhs_evaluations;
}

// The accepted steps of an adaptive run: t_j and h_j, for replay on a frozen mesh.
struct MeshRecorder {
  std::vector<double>* t;
  std::vector<double>* h;
  template <class S>
  void operator()(double tj, double hj, const S*, const S*) const {
    t->push_back(tj);
    h->push_back(hj);
  }
};

// Adaptive integration of a rhs of the scalar S, recording the mesh into r when asked.
template <class S, class Rhs>
IntegrationStats integrate_adaptive(Rhs& f, int size, int n_err, const Problem& p, S* x, Result& r) {
  Rk87Workspace<S> ws;
  ws.resize(size);
  if (p.record_mesh) {
    return rk87_integrate(f, size, n_err, p.t0, p.tf, x, p.integrator, ws, MeshRecorder{&r.mesh_t, &r.mesh_h});
  }
  return rk87_integrate(f, size, n_err, p.t0, p.tf, x, p.integrator, ws);
}

SENS_END_NAMESPACE
