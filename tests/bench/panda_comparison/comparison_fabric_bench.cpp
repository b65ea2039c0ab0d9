// Time and instructions per evaluation of the comparison fabric
// (robots/panda comparison_fabric.hpp), over the 64 recorded inputs of its
// reference test in turn, side by side in one run with three references: the
// same fabric assembled from loom's general parts
// (evaluate_comparison_fabric_by_parts), the Panda forward kinematics pass
// alone and one 7x7 Eigen LDLT solve. `--callgrind fabric N` instead evaluates
// N inputs between callgrind's start/stop markers (valgrind --tool=callgrind
// --instr-atstart=no), for an instruction count per evaluation;
// `--callgrind parts|kinematics|ldlt N` do the same for the references.
#include <benchmark/benchmark.h>
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "comparison_fabric_reference.hpp"
#include "loom/robots/panda/comparison_fabric.hpp"

namespace {
using loom::Scalar;
using loom::Vec;
namespace panda = loom::panda;
constexpr int input_count =
    sizeof(loom::test::comparison_reference) / sizeof(loom::test::comparison_reference[0]);

struct Inputs {
  panda::ComparisonFabricInput in[input_count];
  Inputs() {
    for (int k = 0; k < input_count; ++k) {
      const auto& r = loom::test::comparison_reference[k];
      for (int j = 0; j < panda::dof; ++j) in[k].q(j) = r.q[j], in[k].qd(j) = r.qd[j];
      for (int i = 0; i < 3; ++i) in[k].g0(i) = r.g0[i], in[k].g1(i) = r.g1[i];
      in[k].w0 = r.w0;
      in[k].w1 = r.w1;
    }
  }
};
const Inputs inputs;

/// A symmetric positive definite 7x7 metric like the fabric's (the root metric of input 0).
loom::Mat<7, 7> root_metric() {
  static panda::ComparisonFabricData data;
  (void)panda::evaluate_comparison_fabric(panda::ComparisonFabricModel{}, data,
                                          inputs.in[0]);  // ok: a recorded input
  return data.metric;
}

/// One evaluation per iteration, the 64 inputs in turn (Evaluate: the fast path or the parts).
template <typename Data, typename Evaluate>
void run_fabric(benchmark::State& state, Evaluate evaluate) {
  const panda::ComparisonFabricModel model{};
  static Data data;
  int k = 0;
  for (auto _ : state) {
    (void)evaluate(model, data, inputs.in[k]);  // the result is data.solve
    benchmark::DoNotOptimize(data.solve.qdd);
    k = k + 1 == input_count ? 0 : k + 1;
  }
}
void BM_comparison_fabric(benchmark::State& state) {
  run_fabric<panda::ComparisonFabricData>(state, panda::evaluate_comparison_fabric);
}
void BM_comparison_fabric_by_parts(benchmark::State& state) {
  run_fabric<panda::ComparisonFabricPartsData>(state, panda::evaluate_comparison_fabric_by_parts);
}
void BM_reference_kinematics(benchmark::State& state) {
  static panda::PandaKinematicsData<Scalar> d;
  int k = 0;
  for (auto _ : state) {
    (void)panda::forward_kinematics(panda::PandaModel{}, d, inputs.in[k].q,
                                    inputs.in[k].qd);  // finite inputs
    benchmark::DoNotOptimize(d.position_m);
    k = k + 1 == input_count ? 0 : k + 1;
  }
}
void BM_reference_ldlt7(benchmark::State& state) {
  const loom::Mat<7, 7> M = root_metric();
  int k = 0;
  for (auto _ : state) {
    const Vec<7> x = M.ldlt().solve(inputs.in[k].qd);
    benchmark::DoNotOptimize(x);
    k = k + 1 == input_count ? 0 : k + 1;
  }
}
BENCHMARK(BM_comparison_fabric);
BENCHMARK(BM_comparison_fabric_by_parts);
BENCHMARK(BM_reference_kinematics);
BENCHMARK(BM_reference_ldlt7);

int callgrind(const char* what, long n) {
  const panda::ComparisonFabricModel model{};
  static panda::ComparisonFabricData data;
  static panda::ComparisonFabricPartsData parts;
  static panda::PandaKinematicsData<Scalar> d;
  const loom::Mat<7, 7> M = root_metric();
  Vec<7> x = Vec<7>::Zero();
  double check = 0;
  if (std::strcmp(what, "fabric") == 0) {
    CALLGRIND_START_INSTRUMENTATION;
    for (long i = 0; i < n; ++i)
      (void)panda::evaluate_comparison_fabric(model, data, inputs.in[i % input_count]);
    CALLGRIND_STOP_INSTRUMENTATION;
    check = double(data.solve.qdd(0));
  } else if (std::strcmp(what, "parts") == 0) {
    CALLGRIND_START_INSTRUMENTATION;
    for (long i = 0; i < n; ++i)
      (void)panda::evaluate_comparison_fabric_by_parts(model, parts, inputs.in[i % input_count]);
    CALLGRIND_STOP_INSTRUMENTATION;
    check = double(parts.solve.qdd(0));
  } else if (std::strcmp(what, "kinematics") == 0) {
    CALLGRIND_START_INSTRUMENTATION;
    for (long i = 0; i < n; ++i)
      (void)panda::forward_kinematics(panda::PandaModel{}, d, inputs.in[i % input_count].q,
                                      inputs.in[i % input_count].qd);
    CALLGRIND_STOP_INSTRUMENTATION;
    check = double(d.position_m[7](0));
  } else if (std::strcmp(what, "ldlt") == 0) {
    CALLGRIND_START_INSTRUMENTATION;
    for (long i = 0; i < n; ++i) {
      x = M.ldlt().solve(inputs.in[i % input_count].qd);
      benchmark::DoNotOptimize(x);
    }
    CALLGRIND_STOP_INSTRUMENTATION;
    check = double(x(0));
  } else {
    std::fprintf(stderr, "error: unknown case '%s' (fabric, parts, kinematics, ldlt)\n", what);
    return 2;
  }
  std::printf("%ld evaluations of %s, check %g\n", n, what, check);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "--help") == 0) {
    std::printf(
        "usage: loom_bench_comparison_fabric [benchmark options]\n"
        "       loom_bench_comparison_fabric --callgrind fabric|parts|kinematics|ldlt N\n"
        "Times (Google Benchmark) or counts under callgrind one evaluation of the comparison fabric\n"
        "(robots/panda comparison_fabric.hpp) over its 64 recorded inputs, beside the same fabric\n"
        "from loom's general parts, the forward kinematics pass and one 7x7 Eigen LDLT solve.\n");
    return 0;
  }
  if (argc >= 4 && std::strcmp(argv[1], "--callgrind") == 0) return callgrind(argv[2], std::atol(argv[3]));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
