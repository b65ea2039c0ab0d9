// The planted allocation of every heap audit's "planted" test: compiled with the
// firmware flags of the audited library and added to its files, it must be found
// (tests/audit/CMakeLists.txt). Host test code, allocating on purpose.
#include <cstdlib>

namespace loom::audit_plant {
int* planted_new() { return new int(42); }
void planted_delete(int* p) { delete p; }
void* planted_malloc() { return std::malloc(64); }
}  // namespace loom::audit_plant
