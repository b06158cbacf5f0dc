#include "core/flow/chunked_nvector.hpp"

#include <nvector/nvector_serial.h>

#include <Eigen/Core>
#include <algorithm>
#include <vector>

namespace wr {

namespace {

using Map = Eigen::Map<Eigen::VectorXd>;
constexpr long kChunk = 8192;

Map view(N_Vector v) {
  return Map(N_VGetArrayPointer(v), N_VGetLength(v));
}
long chunks(long n) {
  return (n + kChunk - 1) / kChunk;
}

/// f(offset, length) on every chunk.
template <class F>
void each_chunk(long n, const F& f) {
  const long c = chunks(n);
#pragma omp parallel for schedule(static) if (c > 1)
  for (long i = 0; i < c; ++i) f(i * kChunk, std::min(kChunk, n - i * kChunk));
}

/// The chunks' values of f, `per` a chunk, in chunk order.
template <class F>
std::vector<double> per_chunk(long n, int per, const F& f) {
  std::vector<double> out(static_cast<size_t>(chunks(n) * per));
  each_chunk(n, [&](long o, long l) { f(o, l, &out[static_cast<size_t>(o / kChunk * per)]); });
  return out;
}

void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  Map X = view(x), Y = view(y), Z = view(z);
  each_chunk(X.size(),
             [&](long o, long l) { Z.segment(o, l) = a * X.segment(o, l) + b * Y.segment(o, l); });
}

void scale(double c, N_Vector x, N_Vector z) {
  Map X = view(x), Z = view(z);
  each_chunk(X.size(), [&](long o, long l) { Z.segment(o, l) = c * X.segment(o, l); });
}

void product(N_Vector x, N_Vector y, N_Vector z) {
  Map X = view(x), Y = view(y), Z = view(z);
  each_chunk(X.size(), [&](long o, long l) {
    Z.segment(o, l) = X.segment(o, l).cwiseProduct(Y.segment(o, l));
  });
}

double dot(N_Vector x, N_Vector y) {
  Map X = view(x), Y = view(y);
  double s = 0.0;
  for (double p : per_chunk(X.size(), 1, [&](long o, long l, double*out) {
         *out = X.segment(o, l).dot(Y.segment(o, l));
       }))
    s += p;
  return s;
}

double max_norm(N_Vector x) {
  Map X = view(x);
  if (X.size() == 0) return 0.0;
  const std::vector<double> p = per_chunk(X.size(), 1, [&](long o, long l, double* out) {
    *out = X.segment(o, l).cwiseAbs().maxCoeff();
  });
  return *std::max_element(p.begin(), p.end());
}

int linear_combination(int n, double* c, N_Vector* x, N_Vector z) {
  Map Z = view(z);
  each_chunk(Z.size(), [&](long o, long l) {
    // Z may be one of the x: the chunk is formed apart (on the stack), then stored.
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kChunk, 1> acc = c[0] * view(x[0]).segment(o, l);
    for (int k = 1; k < n; ++k) acc += c[k] * view(x[k]).segment(o, l);
    Z.segment(o, l) = acc;
  });
  return 0;
}

int dot_products(int n, N_Vector x, N_Vector* y, double* d) {
  Map X = view(x);
  const std::vector<double> p = per_chunk(X.size(), n, [&](long o, long l, double* out) {
    for (int k = 0; k < n; ++k) out[k] = X.segment(o, l).dot(view(y[k]).segment(o, l));
  });
  for (int k = 0; k < n; ++k) {
    double s = 0.0;
    for (size_t i = static_cast<size_t>(k); i < p.size(); i += static_cast<size_t>(n)) s += p[i];
    d[k] = s;
  }
  return 0;
}

}  // namespace

N_Vector new_chunked_vector(long length, SUNContext ctx) {
  N_Vector v = N_VNew_Serial(length, ctx);
  if (!v) return nullptr;
  v->ops->nvlinearsum = linear_sum;
  v->ops->nvscale = scale;
  v->ops->nvprod = product;
  v->ops->nvdotprod = dot;
  v->ops->nvmaxnorm = max_norm;
  v->ops->nvlinearcombination = linear_combination;
  v->ops->nvdotprodmulti = dot_products;
  return v;
}

}  // namespace wr
