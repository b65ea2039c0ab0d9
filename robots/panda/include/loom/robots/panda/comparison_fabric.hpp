#pragma once
// A Panda fabric for side-by-side performance comparisons: the fabric of a
// published generated-C export, built from loom's parts. The source is
// tud-amr/fabrics (its cpp_bridge, a CasADi 3.6.3 export of a Panda fabric
// that evaluates one root acceleration from (q, qd, w0, w1, g0, g1) with no
// heap); its structure and parameters are theirs, listed here as facts:
//
//  - Root: the 7 joints. Base geometry h = 0 with energy 1/2 0.2 |qd|^2
//    (M = 0.2 I).
//  - 14 joint-limit leaves, x = q_i - q_min,i and q_max,i - q_i (Panda limits):
//    geometry xdd = +0.1 xd^2 / x (not gated); energy L = 0.1 / x s(xd) xd^2
//    with s(xd) = 1/2 (1 - sign(xd)), so M = 0.2 s / x.
//  - Attractor 0: x = p(flange) - g0. Attractor 1: x = (p(flange) - p(link 7
//    origin)) - g1. Each: potential psi = 5 w (|x| + log(1 + exp(-20 |x|)) / 10);
//    energy L = xd' G xd (no 1/2, so M = 2 G), G = (1.7 exp(-(0.75 |x|)^2) + 0.3) I;
//    forcing acceleration-based: xdd = -grad psi, weighted by M. The attractors
//    belong to the forced geometry only; the unforced geometry is base + limits.
//  - Root: the summed specs solved with M + 1e-6 I; execution energy |qd|^2;
//    alpha_ex = eta alpha_ex(unforced) + (1 - eta) alpha_ex(forced),
//    eta = 1/2 (tanh(-0.45 |qd|^2 - 0.5) + 1),
//    beta = 1/2 (tanh(-0.5 (|x_0| - 0.02)) + 1) 6.5 + 0.01 + max(0, alpha_Le - alpha_ex);
//    no boost.
//  - Measured by its publisher's setup side by side with loom on a 2-core
//    x86-64 VM (gcc 12): 12,581 instructions per evaluation at -O2 (callgrind,
//    libm included), about 1.5 us.
//
// How each fact maps onto loom's parts (ComparisonFabricParams holds the numbers):
//  - base: DefaultConfigTerm with lambda_dc = 0.2 + 1e-6 and no pull (k = 0):
//    the solve's 1e-6 I is a term of the root metric here, so it is also in the
//    energy metric that alpha_Le uses;
//  - limits: JointLimitTerm, lambda = 0.2 (M = 0.2 s / x, f = -0.1 s xd^2 / x^2),
//    with only its logarithmic part alpha_0 = 0.1 (pi = 0.1 xd^2 / x). loom's
//    gate is s(0) = 0 where theirs is 1/2: the two differ only at a joint
//    velocity of exactly zero;
//  - attractors: AttractorTerm as forcing terms, m_high = 2 (1.7 + 0.3),
//    m_low = 2 0.3, alpha_m = 0.75, k = 5 w, alpha_psi = 10;
//  - execution energy: ExecutionEnergy with scale 1/2 (L_ex = |qd|^2);
//  - root: solve_with_speed_control with B = 6.5, B_low = 0.01,
//    alpha_beta = 0.5, r = 0.02, alpha_eta = 0.45, L_ex,d = 0, alpha_shift = 0.5,
//    k = 0. loom's alpha has the opposite sign of theirs (qdd = pi + alpha qd),
//    so their -(alpha_ex + beta) is loom's alpha_ex - beta.
//  - Two differences of formulation remain. The generated code pulls back
//    with J'M (h - Jdot qd), a sign default of its map class; loom uses the
//    curvature with its correct sign, M Jdot qd (spec.hpp). And loom solves
//    both the unforced and the forced policy with the energy metric of all
//    terms (the attractors' included), as the paper's forced fabric does.
//
// Two evaluations of the same maths:
//  - evaluate_comparison_fabric: the fast path, one function written for this
//    fabric's fixed structure. It uses the same forward kinematics pass, then
//    only the two points it needs (flange and link-7 origin); the 14 limit
//    leaves go straight onto the diagonal of M and into f and M pi (their
//    Jacobians are +-e_j, and a leaf whose gate is off adds exactly nothing);
//    the attractors' metrics are g I, so they pull back as g J'J, with
//    J_1 = J_flange - J_link7 = z_j x (p_flange - p_link7) column by column;
//    one LDLT of M serves the unforced and the forced solve; the execution
//    energy's metric (I / scale) is used in closed form.
//  - evaluate_comparison_fabric_by_parts: the same fabric assembled from
//    loom's general parts (accumulate() and solve_with_speed_control()), the
//    reference the fast path is tested against.
// On the same machine, at -O2 with libm included (scripts/bench comparison,
// callgrind, the 64 recorded inputs in turn): the fast path 6,209 instructions
// per evaluation (0.49x the generated code's 12,581), the by-parts assembly
// 10,256.
// Both give the same status for the same input (NaN or Inf inputs: qdd = 0 and
// non_finite_input; a joint on or past a limit: out_of_range; a non-finite
// term: non_finite_output; singular metric and zero velocity as the root
// solve reports them) and the same results up to the order of rounding.
//
// Model/Data split as everywhere: ComparisonFabricModel is const, the per
// evaluation scratch is ComparisonFabricData. No heap, no exceptions.
#include "loom/core/fabric.hpp"
#include "loom/core/linalg.hpp"
#include "loom/core/speed_control.hpp"
#include "loom/core/terms/attractor.hpp"
#include "loom/core/terms/default_config.hpp"
#include "loom/core/terms/execution_energy.hpp"
#include "loom/core/terms/joint_limit.hpp"
#include "loom/robots/panda/kinematics.hpp"

namespace loom::panda {

/// Every number of the comparison fabric (see the header comment for their source).
struct ComparisonFabricParams {
  Scalar base_metric = Scalar(0.2) + Scalar(1e-6);  ///< 0.2 I, plus the solve's 1e-6 I
  Scalar limit_metric = Scalar(0.2);                ///< M = 0.2 s / x
  Scalar limit_geometry = Scalar(0.1);              ///< xdd = 0.1 xd^2 / x
  Scalar attractor_gain = Scalar(5);                ///< k = 5 w
  Scalar attractor_sharpness = Scalar(10);          ///< alpha_psi: log(1 + exp(-20 |x|)) / 10
  Scalar attractor_metric_high = Scalar(2) * (Scalar(1.7) + Scalar(0.3));  ///< M = 2 G at x = 0
  Scalar attractor_metric_low = Scalar(2) * Scalar(0.3);                   ///< M = 2 G far away
  Scalar attractor_metric_width = Scalar(0.75);                            ///< alpha_m [1/m]
  Scalar execution_scale = Scalar(0.5);  ///< L_ex = 1/2 |qd|^2 / scale = |qd|^2
  SpeedControlParams speed{.damping_low = Scalar(0.01),
                           .damping_high = Scalar(6.5),
                           .alpha_beta = Scalar(0.5),
                           .radius_r = Scalar(0.02),
                           .alpha_eta = Scalar(0.45),
                           .alpha_shift = Scalar(0.5),
                           .boost_gain_k = Scalar(0),
                           .desired_execution_energy = Scalar(0)};
};

/// What one evaluation takes: the state and the two attractors' goals and weights.
struct ComparisonFabricInput {
  Vec<dof> q = Vec<dof>::Zero();   ///< joint positions [rad]
  Vec<dof> qd = Vec<dof>::Zero();  ///< joint velocities [rad/s]
  Vec<3> g0 = Vec<3>::Zero();      ///< goal of the flange position [m]
  Vec<3> g1 = Vec<3>::Zero();      ///< goal of p(flange) - p(link 7 origin) [m]
  Scalar w0 = Scalar(1);           ///< weight of attractor 0
  Scalar w1 = Scalar(1);           ///< weight of attractor 1
};

/// The immutable part (Model).
struct ComparisonFabricModel {
  PandaModel kinematics{};
  ComparisonFabricParams params{};
};

/// Per-evaluation scratch and results of the fast path (Data). The root
/// channels are meaningful only when solve.status is usable.
struct ComparisonFabricData {
  PandaKinematicsData<Scalar> kinematics{};      ///< frames link0..link7 (flange, hand, TCP not filled)
  Mat<dof, dof> metric = Mat<dof, dof>::Zero();  ///< M_e at the root (the solve's metric)
  Vec<dof> curvature = Vec<dof>::Zero();         ///< f_e at the root
  Vec<dof> geometry_Mpi = Vec<dof>::Zero();      ///< sum M pi of the unforced geometry
  Vec<dof> forcing_Mpi = Vec<dof>::Zero();       ///< sum M pi of the two attractors
  Scalar target_distance = Scalar(0);            ///< |x_0| = |p(flange) - g0| [m]
  RootSolveResult<dof> solve{};                  ///< solve.qdd is the joint acceleration
};

/// Per-evaluation scratch and results of the by-parts reference.
struct ComparisonFabricPartsData {
  PandaKinematicsData<Scalar> kinematics{};
  TaskState<3, dof> flange{};      ///< p(flange), J, Jdot qd
  TaskState<3, dof> link7{};       ///< p(link 7 origin), J, Jdot qd
  TaskState<3, dof> attractor0{};  ///< x_0 = p(flange) - g0
  TaskState<3, dof> attractor1{};  ///< x_1 = p(flange) - p(link 7) - g1
  RootChannels<dof> channels{};
  RootSolveResult<dof> solve{};  ///< solve.qdd is the joint acceleration
};

/// One evaluation, the fast path: forward kinematics, the 18 terms added onto
/// the root in closed form, one factorisation of M for the speed-controlled
/// root solve. data.solve.qdd = 0 with an error status when an input is not
/// finite or the state is outside the fabric's domain.
Status evaluate_comparison_fabric(const ComparisonFabricModel& model, ComparisonFabricData& data,
                                  const ComparisonFabricInput& input);

/// The same evaluation from loom's general parts: forward kinematics, the 18
/// terms pulled back by accumulate(), solve_with_speed_control(). The
/// reference of the fast path.
Status evaluate_comparison_fabric_by_parts(const ComparisonFabricModel& model,
                                           ComparisonFabricPartsData& data,
                                           const ComparisonFabricInput& input);

}  // namespace loom::panda
