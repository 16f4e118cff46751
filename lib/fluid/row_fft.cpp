#include "fluid/row_fft.hpp"

#include <cmath>
#include <utility>

namespace rf {

namespace {
// The stages' radices: 4 first, then 2, 3, 5 and any other prime factor.
std::vector<int> Factor(int n) {
  std::vector<int> r;
  while (n % 4 == 0) {
    r.push_back(4);
    n /= 4;
  }
  for (int p : {2, 3, 5})
    while (n % p == 0) {
      r.push_back(p);
      n /= p;
    }
  for (int p = 7; n > 1; p += 2)
    while (n % p == 0) {
      r.push_back(p);
      n /= p;
    }
  return r;
}
}  // namespace

RowFFT::RowFFT(int n) : n_(n < 1 ? 1 : n), radix_(Factor(n_)) {
  int len = n_;
  for (int r : radix_) {
    const int m = len / r;
    std::vector<double> tr((size_t)m * (r - 1)), ti(tr.size());
    for (int p = 0; p < m; ++p)
      for (int u = 1; u < r; ++u) {
        // e^{-2 pi i p u / len}, the angle reduced exactly to [0, len) first
        const double a = -2.0 * M_PI * (double)(((long long)p * u) % len) / len;
        tr[(size_t)p * (r - 1) + u - 1] = std::cos(a);
        ti[(size_t)p * (r - 1) + u - 1] = std::sin(a);
      }
    tw_re_.push_back(std::move(tr));
    tw_im_.push_back(std::move(ti));
    std::vector<double> cr, ci;
    if (r > 5) {
      cr.resize((size_t)r * r);
      ci.resize(cr.size());
      for (int t = 0; t < r; ++t)
        for (int u = 0; u < r; ++u) {
          const double a = -2.0 * M_PI * (double)((t * u) % r) / r;
          cr[(size_t)t * r + u] = std::cos(a);
          ci[(size_t)t * r + u] = std::sin(a);
        }
    }
    dft_re_.push_back(std::move(cr));
    dft_im_.push_back(std::move(ci));
    len = m;
  }
}

void RowFFT::Transform(int pairs) {
  double *xr = re_.data(), *xi = im_.data(), *yr = wr_.data(), *yi = wi_.data();
  // Stockham, decimation in frequency: a stage of radix r on sequences of
  // length len interleaved with stride s (each entry a block of L = s pairs
  // values) maps inputs p + t m (m = len / r, t < r) to outputs r p + u:
  //     y_{r p + u} = w^{p u} sum_t x_{p + t m} e^{-2 pi i t u / r},
  // w = e^{-2 pi i / len}; the next stage has len / r and stride s r. The
  // result comes out in natural order.
  int len = n_;
  long long L = pairs;
  for (size_t st = 0; st < radix_.size(); ++st) {
    const int r = radix_[st], m = len / r;
    const double *twr = tw_re_[st].data(), *twi = tw_im_[st].data();
    for (int p = 0; p < m; ++p) {
      const double *wr = twr + (size_t)p * (r - 1), *wi = twi + (size_t)p * (r - 1);
      const double *__restrict a0r = xr + p * L, *__restrict a0i = xi + p * L;
      double *__restrict o0r = yr + (long long)r * p * L, *__restrict o0i = yi + (long long)r * p * L;
      if (r == 2) {
        const double *__restrict a1r = a0r + m * L, *__restrict a1i = a0i + m * L;
        double *__restrict o1r = o0r + L, *__restrict o1i = o0i + L;
        const double c1 = wr[0], s1 = wi[0];
        for (long long e = 0; e < L; ++e) {
          const double dr = a0r[e] - a1r[e], di = a0i[e] - a1i[e];
          o0r[e] = a0r[e] + a1r[e];
          o0i[e] = a0i[e] + a1i[e];
          o1r[e] = dr * c1 - di * s1;
          o1i[e] = dr * s1 + di * c1;
        }
      } else if (r == 4) {
        const double *__restrict a1r = a0r + m * L, *__restrict a1i = a0i + m * L;
        const double *__restrict a2r = a1r + m * L, *__restrict a2i = a1i + m * L;
        const double *__restrict a3r = a2r + m * L, *__restrict a3i = a2i + m * L;
        double *__restrict o1r = o0r + L, *__restrict o1i = o0i + L;
        double *__restrict o2r = o1r + L, *__restrict o2i = o1i + L;
        double *__restrict o3r = o2r + L, *__restrict o3i = o2i + L;
        const double c1 = wr[0], s1 = wi[0], c2 = wr[1], s2 = wi[1], c3 = wr[2], s3 = wi[2];
        for (long long e = 0; e < L; ++e) {
          const double t0r = a0r[e] + a2r[e], t0i = a0i[e] + a2i[e];
          const double t1r = a0r[e] - a2r[e], t1i = a0i[e] - a2i[e];
          const double t2r = a1r[e] + a3r[e], t2i = a1i[e] + a3i[e];
          // (a1 - a3) times -i
          const double t3r = a1i[e] - a3i[e], t3i = a3r[e] - a1r[e];
          o0r[e] = t0r + t2r;
          o0i[e] = t0i + t2i;
          const double y1r = t1r + t3r, y1i = t1i + t3i;
          const double y2r = t0r - t2r, y2i = t0i - t2i;
          const double y3r = t1r - t3r, y3i = t1i - t3i;
          o1r[e] = y1r * c1 - y1i * s1;
          o1i[e] = y1r * s1 + y1i * c1;
          o2r[e] = y2r * c2 - y2i * s2;
          o2i[e] = y2r * s2 + y2i * c2;
          o3r[e] = y3r * c3 - y3i * s3;
          o3i[e] = y3r * s3 + y3i * c3;
        }
      } else if (r == 3) {
        const double *__restrict a1r = a0r + m * L, *__restrict a1i = a0i + m * L;
        const double *__restrict a2r = a1r + m * L, *__restrict a2i = a1i + m * L;
        double *__restrict o1r = o0r + L, *__restrict o1i = o0i + L;
        double *__restrict o2r = o1r + L, *__restrict o2i = o1i + L;
        const double c1 = wr[0], s1 = wi[0], c2 = wr[1], s2 = wi[1];
        const double h = 0.86602540378443864676;  // sin(2 pi / 3)
        for (long long e = 0; e < L; ++e) {
          const double sr = a1r[e] + a2r[e], si = a1i[e] + a2i[e];
          const double dr = a1r[e] - a2r[e], di = a1i[e] - a2i[e];
          const double mr = a0r[e] - 0.5 * sr, mi = a0i[e] - 0.5 * si;
          o0r[e] = a0r[e] + sr;
          o0i[e] = a0i[e] + si;
          // y1 = m - i h d, y2 = m + i h d
          const double y1r = mr + h * di, y1i = mi - h * dr;
          const double y2r = mr - h * di, y2i = mi + h * dr;
          o1r[e] = y1r * c1 - y1i * s1;
          o1i[e] = y1r * s1 + y1i * c1;
          o2r[e] = y2r * c2 - y2i * s2;
          o2i[e] = y2r * s2 + y2i * c2;
        }
      } else if (r == 5) {
        const double *__restrict a1r = a0r + m * L, *__restrict a1i = a0i + m * L;
        const double *__restrict a2r = a1r + m * L, *__restrict a2i = a1i + m * L;
        const double *__restrict a3r = a2r + m * L, *__restrict a3i = a2i + m * L;
        const double *__restrict a4r = a3r + m * L, *__restrict a4i = a3i + m * L;
        double *__restrict o1r = o0r + L, *__restrict o1i = o0i + L;
        double *__restrict o2r = o1r + L, *__restrict o2i = o1i + L;
        double *__restrict o3r = o2r + L, *__restrict o3i = o2i + L;
        double *__restrict o4r = o3r + L, *__restrict o4i = o3i + L;
        const double c1 = wr[0], s1 = wi[0], c2 = wr[1], s2 = wi[1], c3 = wr[2], s3 = wi[2], c4 = wr[3],
                     s4 = wi[3];
        const double k1 = 0.30901699437494742410, k2 = -0.80901699437494742410;  // cos(2 pi / 5), cos(4 pi / 5)
        const double q1 = 0.95105651629515357212, q2 = 0.58778525229247312917;   // sin(2 pi / 5), sin(4 pi / 5)
        for (long long e = 0; e < L; ++e) {
          const double b1r = a1r[e] + a4r[e], b1i = a1i[e] + a4i[e];
          const double b2r = a2r[e] + a3r[e], b2i = a2i[e] + a3i[e];
          const double d1r = a1r[e] - a4r[e], d1i = a1i[e] - a4i[e];
          const double d2r = a2r[e] - a3r[e], d2i = a2i[e] - a3i[e];
          o0r[e] = a0r[e] + b1r + b2r;
          o0i[e] = a0i[e] + b1i + b2i;
          const double m1r = a0r[e] + k1 * b1r + k2 * b2r, m1i = a0i[e] + k1 * b1i + k2 * b2i;
          const double m2r = a0r[e] + k2 * b1r + k1 * b2r, m2i = a0i[e] + k2 * b1i + k1 * b2i;
          const double n1r = q1 * d1r + q2 * d2r, n1i = q1 * d1i + q2 * d2i;  // y1, y4 = m1 -+ i n1
          const double n2r = q2 * d1r - q1 * d2r, n2i = q2 * d1i - q1 * d2i;  // y2, y3 = m2 -+ i n2
          const double y1r = m1r + n1i, y1i = m1i - n1r, y4r = m1r - n1i, y4i = m1i + n1r;
          const double y2r = m2r + n2i, y2i = m2i - n2r, y3r = m2r - n2i, y3i = m2i + n2r;
          o1r[e] = y1r * c1 - y1i * s1;
          o1i[e] = y1r * s1 + y1i * c1;
          o2r[e] = y2r * c2 - y2i * s2;
          o2i[e] = y2r * s2 + y2i * c2;
          o3r[e] = y3r * c3 - y3i * s3;
          o3i[e] = y3r * s3 + y3i * c3;
          o4r[e] = y4r * c4 - y4i * s4;
          o4i[e] = y4r * s4 + y4i * c4;
        }
      } else {  // a prime beyond 5: the direct sum
        const double *cr = dft_re_[st].data(), *ci = dft_im_[st].data();
        for (int u = 0; u < r; ++u) {
          double *__restrict our = o0r + u * L, *__restrict oui = o0i + u * L;
          const double c = u > 0 ? wr[u - 1] : 1.0, s = u > 0 ? wi[u - 1] : 0.0;
          for (long long e = 0; e < L; ++e) {
            double sr = 0, si = 0;
            for (int t = 0; t < r; ++t) {
              const double ar = a0r[e + t * m * L], ai = a0i[e + t * m * L];
              const double fr = cr[(size_t)t * r + u], fi = ci[(size_t)t * r + u];
              sr += ar * fr - ai * fi;
              si += ar * fi + ai * fr;
            }
            our[e] = sr * c - si * s;
            oui[e] = sr * s + si * c;
          }
        }
      }
    }
    std::swap(xr, yr);
    std::swap(xi, yi);
    len = m;
    L *= r;
  }
  if (xr != re_.data()) {  // the result in the work arrays: they become the data
    re_.swap(wr_);
    im_.swap(wi_);
  }
}

void RowFFT::Buffers(size_t size) {
  for (std::vector<double> *b : {&re_, &im_, &wr_, &wi_}) b->resize(size);
}

void RowFFT::Forward(int rows, const double *in, std::complex<double> *out) {
  const int n = n_, nk = Modes(), P = (rows + 1) / 2;
  Buffers((size_t)n * P);
  for (int p = 0; p < P; ++p) {
    const double *a = in + (size_t)2 * p * n, *b = 2 * p + 1 < rows ? a + n : nullptr;
    for (int i = 0; i < n; ++i) {
      re_[(size_t)i * P + p] = a[i];
      im_[(size_t)i * P + p] = b ? b[i] : 0.0;
    }
  }
  Transform(P);
  for (int p = 0; p < P; ++p)
    for (int k = 0; k < nk; ++k) {
      const int kc = k == 0 ? 0 : n - k;
      const double zr = re_[(size_t)k * P + p], zi = im_[(size_t)k * P + p], cr = re_[(size_t)kc * P + p], ci = im_[(size_t)kc * P + p];
      // X^a = (Z_k + conj Z_{n-k}) / 2, X^b = (Z_k - conj Z_{n-k}) / 2i
      out[(size_t)2 * p * nk + k] = {0.5 * (zr + cr), 0.5 * (zi - ci)};
      if (2 * p + 1 < rows) out[(size_t)(2 * p + 1) * nk + k] = {0.5 * (zi + ci), 0.5 * (cr - zr)};
    }
}

void RowFFT::Inverse(int rows, const std::complex<double> *in, double *out) {
  const int n = n_, nk = Modes(), P = (rows + 1) / 2;
  Buffers((size_t)n * P);
  // Z_k = X^a_k + i X^b_k over the whole spectrum (X_{n-k} = conj X_k), stored
  // with its parts swapped: the forward transform then gives the inverse's
  // (unscaled), parts swapped.
  for (int p = 0; p < P; ++p) {
    const std::complex<double> *xa = in + (size_t)2 * p * nk, *xb = 2 * p + 1 < rows ? xa + nk : nullptr;
    for (int k = 0; k < n; ++k) {
      const bool upper = k >= nk;
      const int kk = upper ? n - k : k;
      const bool real = kk == 0 || 2 * kk == n;
      double ar = xa[kk].real(), ai = real ? 0.0 : xa[kk].imag();
      double br = xb ? xb[kk].real() : 0.0, bi = (xb && !real) ? xb[kk].imag() : 0.0;
      if (upper) {
        ai = -ai;
        bi = -bi;
      }
      re_[(size_t)k * P + p] = ai + br;  // Im Z
      im_[(size_t)k * P + p] = ar - bi;  // Re Z
    }
  }
  Transform(P);
  const double s = 1.0 / n;
  for (int p = 0; p < P; ++p) {
    double *a = out + (size_t)2 * p * n, *b = 2 * p + 1 < rows ? a + n : nullptr;
    for (int i = 0; i < n; ++i) {
      a[i] = s * im_[(size_t)i * P + p];
      if (b) b[i] = s * re_[(size_t)i * P + p];
    }
  }
}

}  // namespace rf
