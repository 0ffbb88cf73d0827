// sens: the Butcher tableau of Verner's "most efficient" 9(8) embedded Runge-Kutta pair.
//
// Source: J. H. Verner, "Numerically optimal Runge-Kutta pairs with interpolants", Numer.
// Algorithms 53 (2010) 383-396; the pair "RKV98.IIa (efficient)", coefficients as published on
// Verner's site (people.math.sfu.ca/~jverner, file
// RKV98.IIa.Efficient.000000349.081209.CoeffsOnlyFLOAT6040, 40 significant digits) and, exactly
// (rationals and rationals in sqrt(6)), in the Vern9 tableau of Julia's OrdinaryDiffEq
// (lib/OrdinaryDiffEqVerner/src/verner_tableaus.jl).
//
// The pair has 16 stages, with the notation of rk87_tableau.hpp (0-based stages, stage s = 0 is the
// paper's stage 1):
//
//   k_s  = f(t_0 + c_s h,  y_0 + h * sum_{j<s} a_sj k_j),            s = 0..15
//   y_1  = y_0 + h * sum_s b_s    k_s     (9th order: the propagated solution)
//   yh_1 = y_0 + h * sum_s bhat_s k_s     (8th order: only used for the error estimate)
//   est  = y_1 - yh_1 = h * sum_s e_s k_s,  e_s = b_s - bhat_s  (O(h^9))
//
// Stage 15 (the paper's 16) only feeds the embedded formula, and b does not use it; stages 14 and
// 15 both sit at c = 1. The pair is not FSAL: a step costs 15 new evaluations.
//
// Many coefficients are irrational (rationals plus rationals times sqrt(6)). Each literal below is
// the correctly rounded double of the published value (17 significant digits, which identify that
// double; those published as short rationals are written as the ratio of two exactly representable
// integers, as in rk87_tableau.hpp). They were checked against Verner's 40-digit values and, where
// the exact expression was at hand, against it; the Float64 literals of the Julia source differ
// from the correctly rounded values in several places (a_{15,6} by 1.2e-15). With these doubles
// every order condition up to order 9 (486 trees) holds for b to 1.3e-16 and every one up to order 8
// for bhat to 7.4e-16 (tests/core/test_integrator_methods.cpp checks them all).
//
// Data only, no standard header: NVRTC compiles it (see the CUDA note in rk87_tableau.hpp).
#pragma once

#include <sens/config.hpp>

SENS_BEGIN_NAMESPACE

// clang-format off
struct Verner98Tableau {
  static constexpr int stages = 16;
  static constexpr int order = 9;           // of b (the propagated solution)
  static constexpr int embedded_order = 8;  // of bhat

  // Nodes c_s.
  static constexpr double c[16] = {
      0.0,
      1731.0 / 50000.0,
      0.097024350638780441,
      0.14553652595817068,
      561.0 / 1000.0,
      0.229007911590485,
      0.54499208840951496,
      129.0 / 200.0,
      387.0 / 800.0,
      6757.0 / 100000.0,
      1.0 / 4.0,
      0.65906506187309988,
      4103.0 / 5000.0,
      2253.0 / 2500.0,
      1.0,
      1.0,
  };

  // Runge-Kutta matrix a[s][j], j < s; strictly lower triangular. Columns 1 to 4 vanish from
  // stage 7 on, and stage 15 does not use stages 13 and 14 (a_cols below lists the nonzeros).
  static constexpr double a[16][16] = {
      {},
      {1731.0 / 50000.0},
      {-0.038933543885728734, 0.13595789452450918},
      {0.03638413148954267, 0.0, 0.109152394468628},
      {2.0257639143939699, 0.0, -7.6380238364962922, 6.1732599221023223},
      {0.051122755894060609, 0.0, 0.0, 0.17708237945550215, 0.00080277624092225019},
      {0.13160063579752163, 0.0, 0.0, -0.29572762526696367, 0.087813780356429519, 0.6213052975225275},
      {43.0 / 600.0, 0.0, 0.0, 0.0, 0.0, 0.33055335789153195, 0.24277997544180138},
      {7353.0 / 102400.0, 0.0, 0.0, 0.0, 0.0, 0.32943802832281771, 0.11651900292718229, -3483.0 / 102400.0},
      {0.048367576463406468, 0.0, 0.0, 0.0, 0.0, 0.039289899256761643, 0.10547409458903446,
       -0.021438652846483126, -0.10412291746271944},
      {-0.026645614872014785, 0.0, 0.0, 0.0, 0.0, 1.0 / 30.0, -0.16310722448724671, 0.033960816841277615,
       0.1572319413814626, 0.21522674780318796},
      {0.036890092487086225, 0.0, 0.0, 0.0, 0.0, -0.1465181576725543, 0.22425777681720244,
       0.022944057170660725, -0.0035850052905728761, 0.086692233164443855, 0.43838406519683376},
      {-0.48660122151133406, 0.0, 0.0, 0.0, 0.0, -6.3046026502828534, -0.28124561828947259,
       -2.6790192362198493, 0.51881566392415757, 1.3653531876033418, 5.8850910885039465, 2.8028087862720628},
      {0.41853674577534716, 0.0, 0.0, 0.0, 0.0, 6.7245475819064593, -0.42544428016461178,
       3.3432791530012658, 0.61708166311753776, -0.92996612393993283, -6.0999488047510111,
       -3.0022061878893989, 0.25532025294434457},
      {-0.77937408612288461, 0.0, 0.0, 0.0, 0.0, -13.937342538107776, 1.2520488533793572,
       -14.69150040801687, -0.49470505853314167, 2.2429749091462368, 13.367893803828643, 14.396650486650687,
       -0.79758133317767999, 0.44093537095342777},
      {2.0580513374668863, 0.0, 0.0, 0.0, 0.0, 22.357937727968032, 0.90949810997556335, 35.891100982402641,
       -3.4425150276244536, -4.8654813580363685, -18.909803813543427, -34.263544480304517,
       1.2647565216956427},
  };

  // 9th-order weights (b_1..b_6 and b_15 vanish).
  static constexpr double b[16] = {
      0.014611976858423152, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.39152118623313392, 0.23109325002895065,
      0.12747667699928525, 0.22464341762041579, 0.5684352689748513, 0.058258715572158275,
      0.13643174034822156, 0.030570139830827976, 0.0,
  };

  // 8th-order embedded weights (bhat_1..bhat_6, bhat_13 and bhat_14 vanish).
  static constexpr double bhat[16] = {
      0.01996996514886773, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.1914993049493301, 0.088570718482084379,
      0.11405602348659656, 0.25331638053451072, -2.0565643862409408, 0.340809679901312, 0.0, 0.0,
      0.048342313738239585,
  };

  // Error weights e = b - bhat (rounded once more; only the error estimate uses them).
  static constexpr double e[16] = {
      b[0] - bhat[0], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      b[7] - bhat[7],   b[8] - bhat[8],   b[9] - bhat[9],   b[10] - bhat[10], b[11] - bhat[11],
      b[12] - bhat[12], b[13] - bhat[13], b[14] - bhat[14], b[15] - bhat[15],
  };

  // Sparsity, as in rk87_tableau.hpp: row s of a has a_nnz[s] nonzero entries, in the columns
  // a_cols[s][0..a_nnz[s]-1] (ascending; the rest of the row is padding).
  static constexpr int a_nnz[16] = {0, 1, 2, 2, 3, 3, 4, 3, 4, 5, 6, 7, 8, 9, 10, 9};
  static constexpr int a_cols[16][15] = {
      {},
      {0},
      {0, 1},
      {0, 2},
      {0, 2, 3},
      {0, 3, 4},
      {0, 3, 4, 5},
      {0, 5, 6},
      {0, 5, 6, 7},
      {0, 5, 6, 7, 8},
      {0, 5, 6, 7, 8, 9},
      {0, 5, 6, 7, 8, 9, 10},
      {0, 5, 6, 7, 8, 9, 10, 11},
      {0, 5, 6, 7, 8, 9, 10, 11, 12},
      {0, 5, 6, 7, 8, 9, 10, 11, 12, 13},
      {0, 5, 6, 7, 8, 9, 10, 11, 12},
  };
  static constexpr int b_nnz = 9;
  static constexpr int b_cols[9] = {0, 7, 8, 9, 10, 11, 12, 13, 14};
  static constexpr int bhat_nnz = 8;
  static constexpr int bhat_cols[8] = {0, 7, 8, 9, 10, 11, 12, 15};
  static constexpr int e_nnz = 10;
  static constexpr int e_cols[10] = {0, 7, 8, 9, 10, 11, 12, 13, 14, 15};
};
// clang-format on

SENS_END_NAMESPACE
