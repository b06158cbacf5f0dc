// SUNDIALS vectors for KINSOL's Anderson acceleration, their arithmetic in Eigen's
// kernels and work-shared over the threads in fixed chunks.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_nvector.h>

namespace wr {

/// A serial N_Vector of `length` doubles (N_VGetArrayPointer reads and writes it)
/// whose operations KINSOL's fixed-point iteration calls every iteration (linear sum,
/// scale, product, dot product, max norm, linear combination, several dot products)
/// run Eigen's vectorised kernels over chunks of 8192 entries shared among the
/// threads.  A sum is formed chunk by chunk and the chunks' sums added in order, so
/// that a result is the same bits for any number of threads.  Vectors cloned from it
/// (KINSOL's own) have the same operations.  The serial vector's own kernels keep one
/// scalar accumulator: with five vectors of history, KINSOL's 35 passes an iteration
/// cost 4-7 ms on a 60,480-entry state, more than half the flow's own iteration
/// (docs/performance.md, "Anderson acceleration's vector arithmetic").
/// Returns nullptr if SUNDIALS cannot allocate it; N_VDestroy frees it.
N_Vector new_chunked_vector(long length, SUNContext ctx);

}  // namespace wr
