// Zero heap use in the control path: 10,000 evaluations of a 3-DoF fabric
// (forward + backward pass + root solve + speed control + integration) make
// no allocation through malloc/calloc/realloc/free or any operator new
// (counted by tests/support/alloc_counter.cpp, linked into this binary).
#include <doctest/doctest.h>

#include <cstdlib>

#include "core_test_support.hpp"
#include "loom/test/alloc_counter.hpp"

using namespace loom;
using loom::test::S;

TEST_CASE("the allocation counter sees malloc and operator new (this test can fail)") {
  loom::test::AllocationWindow window;
  void* volatile p = std::malloc(16);
  std::free(p);
  int* volatile i = new int(3);
  delete i;
  CHECK(window.allocations() >= 2);
}

TEST_CASE("10,000 evaluations of a 3-DoF fabric with speed control allocate nothing") {
  test::PlanarChainMap<3> chain;
  chain.lengths = Vec<3>(S(1), S(0.8), S(0.5));
  JointLimitTerm limit;
  const auto fabric = make_fabric<3>(
      attach(compose_maps(OffsetMap<2>{Vec<2>(S(-1), S(1.2))}, chain), AttractorTerm<2>{}),
      attach(compose_maps(CircleDistanceMap<2>{Vec<2>(S(0.3), S(2.6)), S(0.25)}, chain),
             CircleRepulsionTerm{}),
      attach(OffsetMap<3>{Vec<3>(S(1.57), S(-1.57), S(-1.57))}, DefaultConfigTerm<3>{}),
      attach(CoordinateLimitMap<3>::lower(0, S(-3.2)), limit),
      attach(CoordinateLimitMap<3>::upper(0, S(3.2)), limit),
      attach(CoordinateLimitMap<3>::lower(1, S(-3.2)), limit),
      attach(CoordinateLimitMap<3>::upper(1, S(3.2)), limit),
      attach(CoordinateLimitMap<3>::lower(2, S(-3.2)), limit),
      attach(CoordinateLimitMap<3>::upper(2, S(3.2)), limit),
      attach(compose_maps(IdentityMap<2>{}, chain), ExecutionEnergy<2>::for_desired_speed(S(1))));
  decltype(fabric)::Data data;
  SpeedControlParams params;
  Vec<3> q(S(1.57), S(-1.57), S(-1.57)), qd = Vec<3>::Zero();
  int usable = 0;
  loom::test::AllocationWindow window;
  for (int i = 0; i < 10000; ++i) {
    // each step's status is r.status of its solve, counted in usable
    (void)euler_step(q, qd, S(0.001), [&](const Vec<3>& qq, const Vec<3>& vv) {
      // evaluate()'s status is data.channels.status, which the solve returns (counted in usable)
      (void)evaluate(fabric, data, qq, vv);
      const RootSolveResult<3> r =
          solve_with_speed_control(data.channels, vv, std::get<0>(data.states).x.norm(), params);
      if (is_usable(r.status)) ++usable;
      return r.qdd;
    });
  }
  CHECK(window.allocations() == 0);
  CHECK(usable == 10000);
}
