// SUNDIALS's serial vector operations, compiled with the project's optimisation. Debian builds SUNDIALS
// without optimisation (every value goes through the stack), and on the reconstruction's 9 entries the
// vector operations were most of CVODE's time. These do the same arithmetic, element by element and in
// the same order, with the same special cases of the coefficients (a = ±1, a = ±b, an output that is an
// input), so CVODE's results are the same bits (`serial_vector_ops_test` holds each one to SUNDIALS's).
#pragma once

#include <nvector/nvector_serial.h>

namespace hil::reconstruction {

// Replaces the operations of serial vector `v` that CVODE and its fixed-point solver call per step with
// ours; vectors cloned from `v` (CVODE's own) inherit them. The others stay SUNDIALS's.
void use_compiled_serial_ops(N_Vector v);

}  // namespace hil::reconstruction
