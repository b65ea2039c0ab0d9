#pragma once
// One recorded evaluation of the comparison fabric (comparison_fabric.hpp):
// the input and what the fabric returned, in double (hexadecimal literals in
// comparison_fabric_reference.hpp, so the values are exact).
namespace loom::test {

struct ComparisonReferenceRecord {
  double q[7], qd[7], g0[3], g1[3], w0, w1;
  double qdd[7];
  double alpha_ex0, alpha_ex_psi, alpha_Le, eta, s_beta, beta_reg;
};

}  // namespace loom::test
