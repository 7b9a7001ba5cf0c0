#include "hil/reconstruction/serial_vector_ops.hpp"

#include <cmath>

namespace hil::reconstruction {
namespace {

sunindextype length(N_Vector v) { return NV_LENGTH_S(v); }
sunrealtype* data(N_Vector v) { return NV_DATA_S(v); }

// y ← a·x + y, with a = ±1 as an addition or a subtraction.
void add_scaled_to(sunrealtype a, N_Vector x, N_Vector y) {
  const sunindextype n = length(x);
  const sunrealtype* xd = data(x);
  sunrealtype* yd = data(y);
  if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) yd[i] += xd[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) yd[i] -= xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) yd[i] += a * xd[i];
  }
}

// z = a·x + b·y. The cases are tried in SUNDIALS's order: each gives its own rounding.
void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  if (b == 1.0 && z == y) return add_scaled_to(a, x, y);
  if (a == 1.0 && z == x) return add_scaled_to(b, y, x);
  const sunindextype n = length(x);
  const sunrealtype* xd = data(x);
  const sunrealtype* yd = data(y);
  sunrealtype* zd = data(z);
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
  } else if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
  } else if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
  } else if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = (b * yd[i]) + xd[i];
  } else if (b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) + yd[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = (b * yd[i]) - xd[i];
  } else if (b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) - yd[i];
  } else if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
  }
}

// z = c·x: in place always as a product, otherwise c = 1 a copy and c = −1 a negation.
void scale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = length(x);
  sunrealtype* xd = data(x);
  if (z == x) {
    for (sunindextype i = 0; i < n; ++i) xd[i] *= c;
    return;
  }
  sunrealtype* zd = data(z);
  if (c == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

void fill(sunrealtype c, N_Vector z) {
  for (sunindextype i = 0, n = length(z); i < n; ++i) data(z)[i] = c;
}
void product(N_Vector x, N_Vector y, N_Vector z) {
  for (sunindextype i = 0, n = length(x); i < n; ++i) data(z)[i] = data(x)[i] * data(y)[i];
}
void quotient(N_Vector x, N_Vector y, N_Vector z) {
  for (sunindextype i = 0, n = length(x); i < n; ++i) data(z)[i] = data(x)[i] / data(y)[i];
}
void absolute(N_Vector x, N_Vector z) {
  for (sunindextype i = 0, n = length(x); i < n; ++i) data(z)[i] = std::fabs(data(x)[i]);
}
void inverse(N_Vector x, N_Vector z) {
  for (sunindextype i = 0, n = length(x); i < n; ++i) data(z)[i] = 1.0 / data(x)[i];
}
void add_constant(N_Vector x, sunrealtype b, N_Vector z) {
  for (sunindextype i = 0, n = length(x); i < n; ++i) data(z)[i] = data(x)[i] + b;
}

sunrealtype dot(N_Vector x, N_Vector y) {
  sunrealtype sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) sum += data(x)[i] * data(y)[i];
  return sum;
}
sunrealtype max_norm(N_Vector x) {
  sunrealtype max = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    if (std::fabs(data(x)[i]) > max) max = std::fabs(data(x)[i]);
  }
  return max;
}
sunrealtype minimum(N_Vector x) {
  sunrealtype min = data(x)[0];
  for (sunindextype i = 1, n = length(x); i < n; ++i) {
    if (data(x)[i] < min) min = data(x)[i];
  }
  return min;
}
sunrealtype weighted_square_sum(N_Vector x, N_Vector w) {
  sunrealtype sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    const sunrealtype product = data(x)[i] * data(w)[i];
    sum += product * product;
  }
  return sum;
}
// SUNDIALS's square root of the mean: 0 for a sum that is not positive.
sunrealtype weighted_rms_norm(N_Vector x, N_Vector w) {
  const sunrealtype mean = weighted_square_sum(x, w) / static_cast<sunrealtype>(length(x));
  return mean <= 0.0 ? 0.0 : std::sqrt(mean);
}

}  // namespace

void use_compiled_serial_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvscale = scale;
  ops->nvconst = fill;
  ops->nvprod = product;
  ops->nvdiv = quotient;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvdotprod = dot;
  ops->nvdotprodlocal = dot;
  ops->nvmaxnorm = max_norm;
  ops->nvmaxnormlocal = max_norm;
  ops->nvmin = minimum;
  ops->nvminlocal = minimum;
  ops->nvwrmsnorm = weighted_rms_norm;
  ops->nvwsqrsumlocal = weighted_square_sum;
}

}  // namespace hil::reconstruction
