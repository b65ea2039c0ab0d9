// LOOM_DEMAND's failure path (demand.hpp): out of line, so a check costs a compare and a branch
// at its call site.
#include "loom/core/demand.hpp"

namespace loom {

namespace {
DemandHandler demand_handler = nullptr;
}  // namespace

DemandHandler set_demand_handler(DemandHandler handler) {
  const DemandHandler before = demand_handler;
  demand_handler = handler;
  return before;
}

namespace detail {
void demand_failed(const char* condition, const char* file, int line) {
  if (demand_handler != nullptr) demand_handler(condition, file, line);
  __builtin_trap();
}
}  // namespace detail

}  // namespace loom
