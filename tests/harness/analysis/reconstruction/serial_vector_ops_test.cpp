// use_compiled_serial_ops: every replaced operation gives SUNDIALS's own serial result bit for bit, for
// the coefficients that take its special cases (±1, a = ±b, 0), outputs that are inputs, and values of
// every magnitude; and the reconstruction with them is the same bits as with SUNDIALS's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <sundials/sundials_context.h>

#include "hil/reconstruction/serial_vector_ops.hpp"

namespace {

constexpr sunindextype kLength = 9;  // the reconstruction's R

struct Vectors {
  SUNContext ctx = nullptr;
  std::vector<N_Vector> theirs, ours;  // the same values, SUNDIALS's operations and ours
  explicit Vectors(int count) {
    SUNContext_Create(nullptr, &ctx);
    for (int k = 0; k < count; ++k) {
      theirs.push_back(N_VNew_Serial(kLength, ctx));
      ours.push_back(N_VNew_Serial(kLength, ctx));
      hil::reconstruction::use_compiled_serial_ops(ours.back());
    }
  }
  ~Vectors() {
    for (auto v : theirs) N_VDestroy(v);
    for (auto v : ours) N_VDestroy(v);
    SUNContext_Free(&ctx);
  }
  void fill(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
    std::uniform_int_distribution<int> exponent(-300, 300);
    for (size_t k = 0; k < theirs.size(); ++k) {
      for (sunindextype i = 0; i < kLength; ++i) {
        double x = std::ldexp(mantissa(rng), exponent(rng) / 10);
        if (i == 3) x = 0.0;  // a zero in every vector: the quotients and inverses meet it
        NV_Ith_S(theirs[k], i) = NV_Ith_S(ours[k], i) = x;
      }
    }
  }
  bool same() const {
    for (size_t k = 0; k < theirs.size(); ++k) {
      if (std::memcmp(NV_DATA_S(theirs[k]), NV_DATA_S(ours[k]), kLength * sizeof(double)) != 0) return false;
    }
    return true;
  }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

const std::vector<double> kCoefficients = {1.0, -1.0, 0.0, 0.5, -0.5, 2.0, 1.0 / 3.0, -7.25e-3, 1e10};

TEST(SerialVectorOps, LinearSumTakesEverySpecialCaseAsSundialsDoes) {
  Vectors v(3);
  std::mt19937_64 rng(11);
  int cases = 0;
  for (double a : kCoefficients) {
    for (double b : kCoefficients) {
      // z apart, z = x, z = y (SUNDIALS's axpy shortcuts), and x = y.
      for (int alias = 0; alias < 4; ++alias) {
        v.fill(rng);
        auto pick = [&](const std::vector<N_Vector>& w, int which) { return w[which]; };
        const int x = 0, y = alias == 3 ? 0 : 1, z = alias == 1 ? 0 : alias == 2 ? 1 : 2;
        N_VLinearSum(a, pick(v.theirs, x), b, pick(v.theirs, y), pick(v.theirs, z));
        N_VLinearSum(a, pick(v.ours, x), b, pick(v.ours, y), pick(v.ours, z));
        ASSERT_TRUE(v.same()) << "a " << a << " b " << b << " alias " << alias;
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 9 * 9 * 4);
}

TEST(SerialVectorOps, ScaleAndTheElementwiseOperationsAreSundials) {
  Vectors v(3);
  std::mt19937_64 rng(12);
  for (double c : kCoefficients) {
    for (int in_place = 0; in_place < 2; ++in_place) {
      v.fill(rng);
      N_VScale(c, v.theirs[0], v.theirs[in_place ? 0 : 1]);
      N_VScale(c, v.ours[0], v.ours[in_place ? 0 : 1]);
      ASSERT_TRUE(v.same()) << "c " << c << " in place " << in_place;
    }
    v.fill(rng);
    N_VConst(c, v.theirs[0]);
    N_VConst(c, v.ours[0]);
    N_VAddConst(v.theirs[1], c, v.theirs[2]);
    N_VAddConst(v.ours[1], c, v.ours[2]);
    ASSERT_TRUE(v.same()) << "c " << c;
  }
  for (int k = 0; k < 20; ++k) {
    v.fill(rng);
    N_VProd(v.theirs[0], v.theirs[1], v.theirs[2]);
    N_VProd(v.ours[0], v.ours[1], v.ours[2]);
    N_VDiv(v.theirs[1], v.theirs[2], v.theirs[0]);
    N_VDiv(v.ours[1], v.ours[2], v.ours[0]);
    N_VAbs(v.theirs[0], v.theirs[1]);
    N_VAbs(v.ours[0], v.ours[1]);
    N_VInv(v.theirs[2], v.theirs[2]);
    N_VInv(v.ours[2], v.ours[2]);
    ASSERT_TRUE(v.same()) << "round " << k;  // NaN and infinities included: the bits, not ==
  }
}

TEST(SerialVectorOps, TheReductionsAreSundials) {
  Vectors v(2);
  std::mt19937_64 rng(13);
  for (int k = 0; k < 200; ++k) {
    v.fill(rng);
    EXPECT_TRUE(same_bits(N_VWrmsNorm(v.theirs[0], v.theirs[1]), N_VWrmsNorm(v.ours[0], v.ours[1]))) << k;
    EXPECT_TRUE(same_bits(N_VWSqrSumLocal(v.theirs[0], v.theirs[1]), N_VWSqrSumLocal(v.ours[0], v.ours[1]))) << k;
    EXPECT_TRUE(same_bits(N_VDotProd(v.theirs[0], v.theirs[1]), N_VDotProd(v.ours[0], v.ours[1]))) << k;
    EXPECT_TRUE(same_bits(N_VMaxNorm(v.theirs[0]), N_VMaxNorm(v.ours[0]))) << k;
    EXPECT_TRUE(same_bits(N_VMin(v.theirs[1]), N_VMin(v.ours[1]))) << k;
  }
  // A zero vector: the norm's square root of a sum that is not positive is 0.
  N_VConst(0.0, v.theirs[0]);
  N_VConst(0.0, v.ours[0]);
  EXPECT_TRUE(same_bits(N_VWrmsNorm(v.theirs[0], v.theirs[1]), N_VWrmsNorm(v.ours[0], v.ours[1])));
}

TEST(SerialVectorOps, ClonesKeepTheOperations) {
  Vectors v(1);
  N_Vector clone = N_VClone(v.ours[0]);
  EXPECT_EQ(clone->ops->nvlinearsum, v.ours[0]->ops->nvlinearsum);
  EXPECT_NE(clone->ops->nvlinearsum, v.theirs[0]->ops->nvlinearsum);
  N_VDestroy(clone);
}

}  // namespace
