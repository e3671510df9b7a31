// Built by the Layering.* tests (CMakeLists.txt), never by default: a solver-layer file that
// includes a header of an upper layer (refine). Linked to radmatch_solvers alone it must fail
// to compile; linked to radmatch_refine too it compiles, so the failure is the layering's.
#include "refine/refine.h"
#include "solvers/registry.h"

int main() { return radmatch::all_solvers().empty() ? 1 : 0; }
