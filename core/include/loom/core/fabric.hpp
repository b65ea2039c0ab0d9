#pragma once
// The forward and backward passes of the paper's "Execution of the forced
// fabric" (section "Execution and algorithms"): every term is evaluated in its
// task space and pulled back to the root in four channels,
//   energy     (M_e, f_e)     the energy specs of all geometric and forcing terms,
//   geometry   M_e pi         the geometric terms' policies, as sum M pi,
//   forcing    M_e pi_f       the forcing terms' policies (pulled back as forces),
//   execution  (M_ex, f_ex)   the execution-energy specs,
// whose root results the speed-control solve (speed_control.hpp) combines.
// Both policy channels are prioritised by the energy metric M_e (the root
// solve takes pi = M_e^-1 sum M pi), so they keep only their sums M pi.
//
// Two ways to use it:
//  - accumulate(channels, state, term) for one term at a task state computed
//    elsewhere (a robot with one shared kinematics pass, e.g. the Panda);
//  - a compile-time Fabric<D, Attachment<Map, Term>...> whose evaluate()
//    runs each map from (q, qd) (forward) and folds accumulate() over the
//    tuple (backward). Model (Fabric: maps and term parameters, const) and
//    Data (FabricData: task states and channels, scratch) are separate.
#include <tuple>
#include <type_traits>
#include <utility>

#include "loom/core/linalg.hpp"
#include "loom/core/numeric.hpp"
#include "loom/core/spec.hpp"
#include "loom/core/task_map.hpp"
#include "loom/core/terms/term.hpp"

namespace loom {

/// The four channels at the root of dimension D, plus the scalar energies
/// (energies pull back by composition: L(q, qd) = sum_i L_i(x_i, J_i qd)).
template <int D>
struct RootChannels {
  NaturalSpec<D> energy;
  PolicyChannel<D> geometry;
  PolicyChannel<D> forcing;
  NaturalSpec<D> execution;
  Scalar execution_energy = Scalar(0);  ///< L_ex at the root
  Scalar fabric_energy = Scalar(0);     ///< L_e of the energy channel at the root
  Status status = Status::ok;           ///< worst status met in the pass

  void reset() {
    energy.set_zero();
    geometry.set_zero();
    forcing.set_zero();
    execution.set_zero();
    execution_energy = Scalar(0);
    fabric_energy = Scalar(0);
    status = Status::ok;
  }
};

/// The root channels of a batch of many terms (the collision barriers of a
/// robot, say), summed on their own and added onto RootChannels once
/// (add_to): the metrics are kept as lower triangles (SymmetricSum), half the
/// additions of a full matrix per term. accumulate() fills it as it fills
/// RootChannels.
template <int D>
struct RootChannelBatch {
  struct Natural {
    SymmetricSum<D> M;
    Vec<D> f = Vec<D>::Zero();
  };
  Natural energy;
  PolicyChannel<D> geometry;
  PolicyChannel<D> forcing;
  Natural execution;
  Scalar execution_energy = Scalar(0);
  Scalar fabric_energy = Scalar(0);
  Status status = Status::ok;

  void reset() {
    energy.M.set_zero();
    energy.f.setZero();
    geometry.set_zero();
    forcing.set_zero();
    execution.M.set_zero();
    execution.f.setZero();
    execution_energy = Scalar(0);
    fabric_energy = Scalar(0);
    status = Status::ok;
  }
  /// channels += this batch (the status: the worse of the two).
  void add_to(RootChannels<D>& channels) const {
    energy.M.add_to(channels.energy.M);
    channels.energy.f += energy.f;
    channels.geometry.Mpi += geometry.Mpi;
    channels.forcing.Mpi += forcing.Mpi;
    execution.M.add_to(channels.execution.M);
    channels.execution.f += execution.f;
    channels.execution_energy += execution_energy;
    channels.fabric_energy += fabric_energy;
    channels.status = worst(channels.status, status);
  }
};

/// Whether a term evaluation adds nothing but its energy: M, f and M pi all
/// exactly zero (a velocity-gated metric that is off). Its pullback is zero.
template <typename Term, int N>
bool adds_only_energy(const TermEval<N>& e) {
  const bool metric_zero = has_isotropic_metric<Term> ? e.M(0, 0) == Scalar(0) : e.M.isZero(Scalar(0));
  return metric_zero && e.f.isZero(Scalar(0)) && e.Mpi.isZero(Scalar(0));
}

/// The backward half of accumulate(): pull the evaluation `e` of `term` at
/// `state` back into the channels (RootChannels or RootChannelBatch) by
/// term.role(). For callers that evaluate a term before they build its
/// state's Jacobian (and skip that when adds_only_energy(e)): `e` must be
/// term.evaluate(state.x, state.xd) with a usable status.
template <typename Channels, typename State, typename Term>
void pull_back(Channels& channels, const State& state, const Term& term, const TermEval<State::dim>& e) {
  constexpr int N = State::dim;
  // Metric pullback and bias M Jdot qd, as g J'J and g Jdot qd for an isotropic metric g I.
  constexpr bool isotropic = has_isotropic_metric<Term>;
  const auto pull_metric = [&](auto& into) {
    if constexpr (isotropic)
      add_pulled_isotropic_metric(into, e.M(0, 0), state);
    else
      add_pulled_metric(into, e.M, state);
  };
  const auto bias = [&] {
    if constexpr (isotropic)
      return isotropic_metric_bias(e.M(0, 0), state);
    else
      return metric_bias(e.M, state);
  };
  const bool zero = adds_only_energy<Term>(e);
  switch (term.role()) {
    case TermRole::geometric:
      channels.fabric_energy += e.L;
      if (zero) break;
      {
        const Vec<N> b = bias();
        pull_metric(channels.energy.M);
        add_pulled_covector(channels.energy.f, Vec<N>(e.f + b), state);
        add_pulled_covector(channels.geometry.Mpi, Vec<N>(e.Mpi - b), state);
      }
      break;
    case TermRole::forcing:
      channels.fabric_energy += e.L;
      if (zero) break;
      {
        const Vec<N> b = bias();
        pull_metric(channels.energy.M);
        add_pulled_covector(channels.energy.f, Vec<N>(e.f + b), state);
        add_pulled_covector(channels.forcing.Mpi, e.Mpi, state);
      }
      break;
    case TermRole::lagrangian:
      channels.fabric_energy += e.L;
      if (zero) break;
      {
        const Vec<N> pulled_f_task = e.f + bias();
        pull_metric(channels.energy.M);
        add_pulled_covector(channels.energy.f, pulled_f_task, state);
        add_pulled_covector(channels.geometry.Mpi, Vec<N>(-pulled_f_task), state);
        add_pulled_covector(channels.forcing.Mpi, e.Mpi, state);
      }
      break;
    case TermRole::execution:
      channels.execution_energy += e.L;
      if (zero) break;
      pull_metric(channels.execution.M);
      add_pulled_covector(channels.execution.f, Vec<N>(e.f + bias()), state);
      break;
  }
  channels.status = worst(channels.status, e.status);
}

/// Evaluate `term` at (state.x, state.xd) and pull each part back into its
/// channel according to term.role() (see TermRole in terms/term.hpp):
///   geometric:  energy += (M, f),  geometry += M pi
///   forcing:    energy += (M, f),  forcing  += M pi as a force (pullback_force)
///   lagrangian: energy += (M, f),  geometry += -f (its own Euler-Lagrange motion),
///               forcing += M pi_l as a force
///   execution:  execution += (M, f), execution_energy += L
/// A term or state that is not usable (non-finite, out of range) contributes
/// nothing; its status is recorded in channels.status (worst wins) and returned.
///
/// `Channels` is RootChannels<D> or RootChannelBatch<D>. `State` is a
/// TaskState<N, D> (dense Jacobian) or one of the structured states of
/// task_map.hpp (CoordinateTaskState, IdentityTaskState), whose pullbacks
/// skip the products with J (spec.hpp, "In-place pullbacks"). The
/// pulled-back parts are added onto the channels in place, and a term that
/// adds_only_energy() (a velocity-gated metric that is off) adds only its
/// energy: its pullback is zero. The results equal the sums of pullback()
/// above, up to the order of rounding.
template <typename Channels, typename State, typename Term>
Status accumulate(Channels& channels, const State& state, const Term& term) {
  static_assert(Term::dim == State::dim, "term dimension must match the task space");
  if (!state_derivatives_finite(state)) {
    channels.status = worst(channels.status, Status::non_finite_input);
    return Status::non_finite_input;
  }
  // A term that says it adds exactly nothing here (a 1-D barrier whose gate is off) is not evaluated.
  if constexpr (requires { term.adds_nothing(state.x, state.xd); })
    if (term.adds_nothing(state.x, state.xd)) return Status::ok;
  const TermEval<State::dim> e = term.evaluate(state.x, state.xd);
  if (!is_usable(e.status)) {
    channels.status = worst(channels.status, e.status);
    return e.status;
  }
  pull_back(channels, state, term, e);
  return e.status;
}

/// A term attached to the task space of a map over the root.
template <typename Map, typename Term>
requires TaskMap<Map>
struct Attachment {
  using map_type = Map;
  using term_type = Term;
  using state_type = map_state_t<Map>;  ///< dense TaskState, or the map's structured state
  static_assert(Map::output_dim == Term::dim, "term dimension must match the map's output");
  Map map{};
  Term term{};
};

template <typename Map, typename Term>
Attachment<Map, Term> attach(const Map& map, const Term& term) {
  return Attachment<Map, Term>{map, term};
}

/// Per-evaluation scratch of a Fabric: each attachment's task state and the
/// root channels (the Data of the Model/Data split).
template <int D, typename... Attachments>
struct FabricData {
  std::tuple<typename Attachments::state_type...> states{};
  RootChannels<D> channels{};
};

/// A fabric over a root of dimension D: a tuple of attachments (the Model).
template <int D, typename... Attachments>
struct Fabric {
  static constexpr int root_dim = D;
  static constexpr int size = sizeof...(Attachments);
  static_assert(((Attachments::map_type::input_dim == D) && ...),
                "every attachment's map must start at the root (use ComposedMap for deeper nodes)");
  using Data = FabricData<D, Attachments...>;
  std::tuple<Attachments...> attachments{};
};

template <int D, typename... Attachments>
Fabric<D, Attachments...> make_fabric(const Attachments&... attachments) {
  return Fabric<D, Attachments...>{std::tuple<Attachments...>{attachments...}};
}

namespace detail {
template <int D, typename... As, std::size_t... I>
void evaluate_attachments(const Fabric<D, As...>& fabric, FabricData<D, As...>& data, const Vec<D>& q,
                          const Vec<D>& qd, std::index_sequence<I...>) {
  // Fixed order (left to right) keeps the sums, and so the results, bit-identical run to run.
  (
      [&] {
        const auto& a = std::get<I>(fabric.attachments);
        auto& state = std::get<I>(data.states);
        const Status s = a.map.evaluate(q, qd, state);
        if (!is_usable(s)) {
          data.channels.status = worst(data.channels.status, s);
          return;
        }
        data.channels.status = worst(data.channels.status, s);
        // Its status is already in data.channels.status (worst wins), which evaluate() returns.
        (void)accumulate(data.channels, state, a.term);
      }(),
      ...);
}
}  // namespace detail

/// Forward pass (every map from (q, qd)) and backward pass (every term pulled
/// back into data.channels). Returns data.channels.status.
template <int D, typename... As>
Status evaluate(const Fabric<D, As...>& fabric, FabricData<D, As...>& data,
                const std::type_identity_t<Vec<D>>& q, const std::type_identity_t<Vec<D>>& qd) {
  data.channels.reset();
  if (!all_finite(q) || !all_finite(qd)) {
    data.channels.status = Status::non_finite_input;
    return data.channels.status;
  }
  detail::evaluate_attachments(fabric, data, q, qd, std::index_sequence_for<As...>{});
  return data.channels.status;
}

}  // namespace loom
