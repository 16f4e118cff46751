// Real discrete Fourier transforms of many rows of the same length at once,
// for the FFT Poisson solver (fluid/fft_poisson.hpp): rows x n real values
// (row after row) to their half spectra rows x (n/2 + 1) and back,
//     X_k = sum_i x_i e^{-2 pi i i k / n}   (forward, unscaled),
//     x_i = (1/n) sum_k X_k e^{+2 pi i i k / n}   (inverse, X_{n-k} = conj X_k),
// the conventions of Eigen's FFT with its HalfSpectrum flag, which it replaces:
// on the paper's grid (76 rows of 360) a forward and inverse transform of all
// rows took 176 us against Eigen's (kissfft, row by row) 230 us, the FFT
// Poisson solve 0.26 ms against 0.33 (docs/PERFORMANCE.md). The arithmetic
// runs at about 7 Gflop/s there, near what one core does without AVX; more
// would need wider vectors or fewer operations (a split radix).
//
// How: two real rows a, b make one complex sequence a + i b; all the pairs are
// transformed together by a Stockham (self-sorting) FFT of mixed radix 4, 2, 3,
// 5 (and any other prime by its direct sum), the pairs contiguous in memory
// and the real and imaginary parts in separate arrays, so that every butterfly
// runs over the whole batch in one vectorisable loop; X^a_k = (Z_k +
// conj Z_{n-k}) / 2 and X^b_k = (Z_k - conj Z_{n-k}) / 2i separate them. The
// inverse is the same transform with the real and imaginary parts swapped.
// A sequence of 2^a 3^b 5^c points costs O(n log n); any n >= 1 works.
#pragma once

#include <complex>
#include <vector>

namespace rf {

class RowFFT {
 public:
  explicit RowFFT(int n = 1);
  int Size() const { return n_; }
  int Modes() const { return n_ / 2 + 1; }
  // in: rows x n reals; out: rows x Modes() complex values.
  void Forward(int rows, const double *in, std::complex<double> *out);
  // in: rows x Modes() half spectra (the imaginary parts of modes 0 and n/2
  // ignored: those of a real row are zero); out: rows x n reals.
  void Inverse(int rows, const std::complex<double> *in, double *out);
  // The radices of the stages, in their order (for tests).
  const std::vector<int> &Radices() const { return radix_; }

 private:
  // The complex transform of pairs sequences held in re_, im_ (n x pairs,
  // the pairs contiguous), in place, by the stages; work arrays wr_, wi_.
  void Transform(int pairs);
  void Buffers(size_t size);  // re_, im_, wr_, wi_ of size values each
  int n_;
  std::vector<int> radix_;
  // Per stage, its twiddles w^{p u} (w = e^{-2 pi i / len}, p < len / r,
  // 1 <= u < r), real and imaginary parts, p-major.
  std::vector<std::vector<double>> tw_re_, tw_im_;
  // The direct sum's coefficients e^{-2 pi i t u / r} of a generic radix.
  std::vector<std::vector<double>> dft_re_, dft_im_;
  std::vector<double> re_, im_, wr_, wi_;
};

}  // namespace rf
