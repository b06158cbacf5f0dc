// The chunked SUNDIALS vectors of the Anderson acceleration: each operation against the
// serial vector's own, and the same bits for any number of threads.
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/flow/chunked_nvector.hpp"

namespace wr {
namespace {

struct Context {
  SUNContext ctx = nullptr;
  Context() { SUNContext_Create(nullptr, &ctx); }
  ~Context() { SUNContext_Free(&ctx); }
};

/// A vector of the given kind filled with values of mixed sign and size.
N_Vector filled(bool chunked, long n, unsigned seed, SUNContext ctx) {
  N_Vector v = chunked ? new_chunked_vector(n, ctx) : N_VNew_Serial(n, ctx);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double* a = N_VGetArrayPointer(v);
  for (long i = 0; i < n; ++i) a[i] = u(gen) * std::pow(10.0, 3.0 * u(gen));
  return v;
}

double largest_gap(N_Vector a, N_Vector b) {
  const double *x = N_VGetArrayPointer(a), *y = N_VGetArrayPointer(b);
  double gap = 0.0;
  for (long i = 0; i < N_VGetLength(a); ++i)
    gap = std::max(gap, std::abs(x[i] - y[i]) / std::max(1.0, std::abs(y[i])));
  return gap;
}

// Lengths inside one chunk, one past a chunk, and a conical harmonic-balance state.
class ChunkedVector : public ::testing::TestWithParam<long> {};

TEST_P(ChunkedVector, EachOperationAgreesWithTheSerialVectorsToRounding) {
  Context c;
  const long n = GetParam();
  N_Vector x = filled(true, n, 1, c.ctx), y = filled(true, n, 2, c.ctx), z = N_VClone(x);
  N_Vector xs = filled(false, n, 1, c.ctx), ys = filled(false, n, 2, c.ctx), zs = N_VClone(xs);
  ASSERT_EQ(z->ops->nvdotprod, x->ops->nvdotprod) << "a clone keeps the operations";
  ASSERT_NE(x->ops->nvdotprod, xs->ops->nvdotprod);

  N_VLinearSum(0.7, x, -1.3, y, z);
  N_VLinearSum(0.7, xs, -1.3, ys, zs);
  EXPECT_LT(largest_gap(z, zs), 1e-15);
  N_VScale(-2.5, x, z);
  N_VScale(-2.5, xs, zs);
  EXPECT_LT(largest_gap(z, zs), 1e-15);
  N_VProd(x, y, z);
  N_VProd(xs, ys, zs);
  EXPECT_LT(largest_gap(z, zs), 1e-15);
  const double scale = std::sqrt(N_VDotProd(xs, xs) * N_VDotProd(ys, ys));
  EXPECT_LT(std::abs(N_VDotProd(x, y) - N_VDotProd(xs, ys)), 1e-13 * scale);
  EXPECT_EQ(N_VMaxNorm(x), N_VMaxNorm(xs));

  // KINSOL's update: z = x - 0.3 y + 0.2 z with z among the terms (each chunk is formed
  // apart, then stored), against the same sums term by term.
  N_VScale(1.0, y, z);
  const double *xa = N_VGetArrayPointer(x), *ya = N_VGetArrayPointer(y);
  double* ea = N_VGetArrayPointer(zs);
  for (long i = 0; i < n; ++i) ea[i] = (xa[i] - 0.3 * ya[i]) + 0.2 * ya[i];
  double cv[3] = {1.0, -0.3, 0.2};
  N_Vector terms[3] = {x, y, z};
  N_VLinearCombination(3, cv, terms, z);
  EXPECT_LT(largest_gap(z, zs), 1e-15);

  double d[2], ds[2];
  N_Vector ys2[2] = {y, x}, ys2s[2] = {ys, xs};
  N_VDotProdMulti(2, x, ys2, d);
  for (int k = 0; k < 2; ++k) ds[k] = N_VDotProd(xs, ys2s[k]);
  for (int k = 0; k < 2; ++k) EXPECT_LT(std::abs(d[k] - ds[k]), 1e-13 * N_VDotProd(xs, xs));
  for (N_Vector v : {x, y, z, xs, ys, zs}) N_VDestroy(v);
}

TEST_P(ChunkedVector, SumsAreTheSameBitsForAnyNumberOfThreads) {
  Context c;
  const long n = GetParam();
  N_Vector x = filled(true, n, 3, c.ctx), y = filled(true, n, 4, c.ctx), z = N_VClone(x);
  const int before = omp_get_max_threads();
  std::vector<double> first;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    double cv[2] = {0.3, -1.1}, d[2];
    N_Vector terms[2] = {x, y};
    N_VLinearCombination(2, cv, terms, z);
    N_VDotProdMulti(2, z, terms, d);
    const std::vector<double> got = {N_VDotProd(x, y), N_VMaxNorm(z), d[0], d[1],
                                     N_VGetArrayPointer(z)[n - 1]};
    if (first.empty())
      first = got;
    else
      for (size_t i = 0; i < got.size(); ++i)
        EXPECT_EQ(got[i], first[i]) << threads << " threads, value " << i;
  }
  omp_set_num_threads(before);
  for (N_Vector v : {x, y, z}) N_VDestroy(v);
}

INSTANTIATE_TEST_SUITE_P(Lengths, ChunkedVector, ::testing::Values(1L, 8193L, 60480L));

}  // namespace
}  // namespace wr
