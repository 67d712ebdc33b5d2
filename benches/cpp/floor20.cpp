// The plain-loop floor of the exhaustive 20-bit q20-trunc sweep: every input code x every n
// in 16..=1024, the lobe of the uniform 20-bit truncating datapath (docs/datapath.md: sub,
// mul, clamp, four squarings) against the f64 cs_16 formula, computing only the maximum
// |error| and the error sum (LSBs), with the same unlit-code skipping as glint (below the
// first code where n*d/16 < 1, the lobe and cs_16 are both exactly 0 and are not visited).
// No ac_fixed: it is not installable on this machine; plain uint64_t arithmetic instead.
//
// Build and run (2 threads):
//   g++ -O3 -march=native -fopenmp benches/cpp/floor20.cpp -o /tmp/floor20
//   OMP_NUM_THREADS=2 /tmp/floor20
// The inner loop is vectorized (g++ 12 `-fopt-info-vec`: "loop vectorized using 32 byte
// vectors"; -march=native on this Xeon prefers 256-bit vectors). Adding
// `-mprefer-vector-width=512` vectorizes it with 64-byte vectors; both builds run within a
// few percent of each other here (BENCHMARKS.md), so either is the floor.
// Prints the max |error|, its sum, the best wall time of 5 runs and ns per nominal sample
// (2^20 + 1 codes x 1009 exponents). The max must equal `glint sweep --config q20-trunc
// --exhaustive --max-error-only --stat lobe_cs16` (an f64 maximum, before glint's exact
// recheck, which for this config changes nothing).
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>

static const int F = 20;
static const uint64_t ONE = 1ull << F;

static inline double pow16(double b) {
  double s = b * b;
  s = s * s;
  s = s * s;
  return s * s;
}

static void sweep(double &max_out, double &sum_out) {
  double mx = 0.0, sum = 0.0;
#pragma omp parallel for schedule(dynamic, 8) reduction(max : mx) reduction(+ : sum)
  for (int n = 16; n <= 1024; ++n) {
    // first code with n*d < 16*ONE (the lobe and cs_16 are 0 below it)
    uint64_t dmax = (16 * ONE - 1) / n;  // largest d with n*d < 16*ONE
    uint64_t x0 = dmax >= ONE ? 0 : ONE - dmax;
    const double a = n / 16.0, inv = 1.0 / ONE, scale = (double)ONE;
    double m = 0.0, s = 0.0;
#pragma omp simd reduction(max : m) reduction(+ : s)
    for (uint64_t x = x0; x <= ONE; ++x) {
      uint64_t d = ONE - x;
      uint64_t mm = (d * n) >> 4;  // mul: F_in + 4 -> F_mul = F, trunc
      uint64_t b = mm >= ONE ? 0 : ONE - mm;
      b = (b * b) >> F;
      b = (b * b) >> F;
      b = (b * b) >> F;
      b = (b * b) >> F;
      double cs = 1.0 - a * (1.0 - (double)x * inv);
      cs = pow16(cs > 0.0 ? cs : 0.0);
      double e = (double)b - cs * scale;
      double ae = std::fabs(e);
      m = ae > m ? ae : m;
      s += e;
    }
    mx = m > mx ? m : mx;
    sum += s;
  }
  max_out = mx;
  sum_out = sum;
}

int main() {
  double mx = 0, sum = 0, best = 1e30;
  for (int r = 0; r < 5; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    sweep(mx, sum);
    double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t < best) best = t;
  }
  double nominal = (double)(ONE + 1) * 1009.0;
  std::printf("threads %d: max |error| %.17g LSB, sum %.6e LSB, best of 5 %.4f s, %.4f ns/nominal sample\n",
              omp_get_max_threads(), mx, sum, best, best * 1e9 / nominal);
  return 0;
}
