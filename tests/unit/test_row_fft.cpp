// The batched real FFT of the Poisson solver (fluid/row_fft.hpp) against the
// direct sums of its definition, in long double: forward half spectra
//     X_k = sum_i x_i e^{-2 pi i i k / n},
// the inverse of a half spectrum (x_i = (1/n) sum_k X_k e^{2 pi i i k / n},
// X_{n-k} = conj X_k), and the round trip, for lengths with every stage kind
// (radix 4, 2, 3, 5 and a prime beyond, 7, 11, 13) and the grids' lengths
// (the paper's 360 and its refinements 540, 810), for odd and even row counts
// (rows are transformed in pairs; an odd one is paired with zeros). The errors
// must stay at round-off: 1e-14 of the largest value times log2 n.
#include <cmath>
#include <complex>
#include <vector>

#include "fluid/row_fft.hpp"
#include "testing.hpp"

using namespace rf;

static double Value(int row, int i) { return std::sin(12.9898 * i + 78.233 * row + 0.37 * i * row) + 0.25 * row + 0.5; }

static PetscErrorCode TestRowFFT() {
  PetscFunctionBeginUser;
  // The radices chosen: 4 first, then 2, 3, 5, then other primes.
  RF_CHECK((RowFFT(360).Radices() == std::vector<int>{4, 2, 3, 3, 5}));
  RF_CHECK((RowFFT(77).Radices() == std::vector<int>{7, 11}));
  double worst = 0;
  for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 13, 15, 16, 25, 30, 49, 77, 90, 96, 360, 540, 810}) {
    RowFFT fft(n);
    RF_CHECK(fft.Modes() == n / 2 + 1);
    const int nk = n / 2 + 1;
    const double tol = 1e-14 * std::fmax(1.0, std::log2((double)n));
    for (int rows : {1, 2, 3, 7}) {
      std::vector<double> x((size_t)rows * n), back((size_t)rows * n);
      for (int r = 0; r < rows; ++r)
        for (int i = 0; i < n; ++i) x[(size_t)r * n + i] = Value(r, i);
      std::vector<std::complex<double>> X((size_t)rows * nk);
      fft.Forward(rows, x.data(), X.data());
      double ef = 0, scale = 0;
      for (int r = 0; r < rows; ++r)
        for (int k = 0; k < nk; ++k) {
          std::complex<long double> s = 0;
          for (int i = 0; i < n; ++i) {
            const long double a = -2.0L * 3.14159265358979323846264338327950288L * (long double)((long long)i * k % n) / n;
            s += (long double)x[(size_t)r * n + i] * std::complex<long double>(std::cos(a), std::sin(a));
          }
          const std::complex<double> d((double)s.real(), (double)s.imag());
          ef = std::fmax(ef, std::abs(X[(size_t)r * nk + k] - d));
          scale = std::fmax(scale, std::abs(d));
        }
      ef /= scale;
      // The inverse of a half spectrum with nonzero imaginary parts at modes 0
      // and n/2 (ignored: a real row has none there), against the direct sum.
      std::vector<std::complex<double>> Y((size_t)rows * nk);
      for (int r = 0; r < rows; ++r)
        for (int k = 0; k < nk; ++k) Y[(size_t)r * nk + k] = {Value(r + 3, k), Value(r + 5, 2 * k + 1)};
      fft.Inverse(rows, Y.data(), back.data());
      double ei = 0, iscale = 0;
      for (int r = 0; r < rows; ++r)
        for (int i = 0; i < n; ++i) {
          long double s = 0;
          for (int k = 0; k < n; ++k) {
            const bool upper = k >= nk;
            const int kk = upper ? n - k : k;
            const bool real = kk == 0 || 2 * kk == n;
            const long double yr = Y[(size_t)r * nk + kk].real();
            const long double yi = real ? 0.0L : (upper ? -1.0L : 1.0L) * Y[(size_t)r * nk + kk].imag();
            const long double a = 2.0L * 3.14159265358979323846264338327950288L * (long double)((long long)i * k % n) / n;
            s += yr * std::cos(a) - yi * std::sin(a);
          }
          const double d = (double)(s / n);
          ei = std::fmax(ei, std::fabs(back[(size_t)r * n + i] - d));
          iscale = std::fmax(iscale, std::fabs(d));
        }
      ei /= iscale;
      // The round trip.
      fft.Inverse(rows, X.data(), back.data());
      double er = 0, xs = 0;
      for (size_t m = 0; m < x.size(); ++m) {
        er = std::fmax(er, std::fabs(back[m] - x[m]));
        xs = std::fmax(xs, std::fabs(x[m]));
      }
      er /= xs;
      worst = std::fmax(worst, std::fmax(ef, std::fmax(ei, er)) / tol);
      if (!(ef <= tol && ei <= tol && er <= tol))
        PetscCall(PetscPrintf(PETSC_COMM_WORLD, "n = %d, rows = %d: forward %.2e, inverse %.2e, round trip %.2e\n", n,
                              rows, ef, ei, er));
      RF_CHECK(ef <= tol);
      RF_CHECK(ei <= tol);
      RF_CHECK(er <= tol);
    }
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "largest error over all lengths and row counts: %.3f of the tolerance\n", worst));
  PetscFunctionReturn(PETSC_SUCCESS);
}

RF_TEST_MAIN(TestRowFFT)
