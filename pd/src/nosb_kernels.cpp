#include "nosb_kernels.hpp"

namespace tfsi::pd::kernels {

void stretch_damage_deformation(std::size_t n, const std::size_t* __restrict off, const std::int32_t* __restrict nbr,
                                const double* __restrict wv, const double* __restrict ilen, double* __restrict mu,
                                const double* __restrict x, const double* __restrict y, const double* __restrict s1,
                                const double* __restrict s2, double* __restrict Nsum, double* __restrict Nlsum,
                                std::uint8_t* __restrict dirty) {
  for (std::size_t i = 0; i < n; ++i) {
    const double xi0 = x[3 * i], xi1 = x[3 * i + 1], xi2 = x[3 * i + 2];
    const double yi0 = y[3 * i], yi1 = y[3 * i + 1], yi2 = y[3 * i + 2];
    const double s1i = s1[i], s2i = s2[i];
    double n00 = 0, n01 = 0, n02 = 0, n10 = 0, n11 = 0, n12 = 0, n20 = 0, n21 = 0, n22 = 0;
    double l00 = 0, l01 = 0, l02 = 0, l10 = 0, l11 = 0, l12 = 0, l20 = 0, l21 = 0, l22 = 0;
    std::uint8_t changed = 0;
    for (std::size_t b = off[i]; b < off[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr[b]);
      const double e0 = x[3 * j] - xi0, e1 = x[3 * j + 1] - xi1, e2 = x[3 * j + 2] - xi2;
      const double Y0 = y[3 * j] - yi0, Y1 = y[3 * j + 1] - yi1, Y2 = y[3 * j + 2] - yi2;
      double m = mu[b];
      const double il = ilen[b];
      const double s2b = (Y0 * Y0 + Y1 * Y1 + Y2 * Y2) * il * il;  // squared bond stretch (14)
      const double a1 = s1i < s1[j] ? s1i : s1[j];
      if (s2b >= a1 * a1 && m > 0.0) {  // rare branch: bond in its softening range
        const double a2 = s2i < s2[j] ? s2i : s2[j];
        const double mn = bilinear(std::sqrt(s2b), a1, a2);
        if (mn < m) {  // (15): never heals
          m = mn;
          mu[b] = m;
          changed = 1;
        }
      }
      const double c = wv[b] * m;
      n00 += c * Y0 * e0; n01 += c * Y0 * e1; n02 += c * Y0 * e2;
      n10 += c * Y1 * e0; n11 += c * Y1 * e1; n12 += c * Y1 * e2;
      n20 += c * Y2 * e0; n21 += c * Y2 * e1; n22 += c * Y2 * e2;
      const double cl = c * il;
      l00 += cl * Y0 * e0; l01 += cl * Y0 * e1; l02 += cl * Y0 * e2;
      l10 += cl * Y1 * e0; l11 += cl * Y1 * e1; l12 += cl * Y1 * e2;
      l20 += cl * Y2 * e0; l21 += cl * Y2 * e1; l22 += cl * Y2 * e2;
    }
    double* N = Nsum + 9 * i;
    N[0] = n00; N[1] = n01; N[2] = n02; N[3] = n10; N[4] = n11; N[5] = n12; N[6] = n20; N[7] = n21; N[8] = n22;
    double* Nl = Nlsum + 9 * i;
    Nl[0] = l00; Nl[1] = l01; Nl[2] = l02; Nl[3] = l10; Nl[4] = l11; Nl[5] = l12; Nl[6] = l20; Nl[7] = l21; Nl[8] = l22;
    if (changed) dirty[i] = 1;
  }
}

template <bool vector_form>
void correspondence_forces(std::size_t n, const std::size_t* __restrict off, const std::int32_t* __restrict nbr,
                           const double* __restrict wv, const double* __restrict ilen, const double* __restrict mu,
                           const double* __restrict x, const double* __restrict y, const double* __restrict G,
                           const int* __restrict motion, double* __restrict f) {
  for (std::size_t i = 0; i < n; ++i) {
    if (motion[i] >= 0) {  // prescribed motion: no force computation
      f[3 * i] = f[3 * i + 1] = f[3 * i + 2] = 0.0;
      continue;
    }
    const double xi0 = x[3 * i], xi1 = x[3 * i + 1], xi2 = x[3 * i + 2];
    const double yi0 = y[3 * i], yi1 = y[3 * i + 1], yi2 = y[3 * i + 2];
    const double* Gi = G + kGStride * i;
    double f0 = 0, f1 = 0, f2 = 0;
    for (std::size_t b = off[i]; b < off[i + 1]; ++b) {
      const std::size_t j = static_cast<std::size_t>(nbr[b]);
      const double* Gj = G + kGStride * j;
      const double e0 = x[3 * j] - xi0, e1 = x[3 * j + 1] - xi1, e2 = x[3 * j + 2] - xi2;
      const double Y0 = y[3 * j] - yi0, Y1 = y[3 * j + 1] - yi1, Y2 = y[3 * j + 2] - yi2;
      // (A_P + A_N) xi = T_c[x_P]<xi> - T_c[x_N]<-xi> of (8) (the weight w mu is common to both)
      const double t0 = (Gi[0] + Gj[0]) * e0 + (Gi[1] + Gj[1]) * e1 + (Gi[2] + Gj[2]) * e2;
      const double t1 = (Gi[3] + Gj[3]) * e0 + (Gi[4] + Gj[4]) * e1 + (Gi[5] + Gj[5]) * e2;
      const double t2 = (Gi[6] + Gj[6]) * e0 + (Gi[7] + Gj[7]) * e1 + (Gi[8] + Gj[8]) * e2;
      // stabilisation (12)-(13), z = Y - F xi at both ends: (c_P + c_N) Y - (c_P F_P + c_N F_N) xi
      const double z0 = (Gi[18] + Gj[18]) * Y0 - ((Gi[9] + Gj[9]) * e0 + (Gi[10] + Gj[10]) * e1 + (Gi[11] + Gj[11]) * e2);
      const double z1 = (Gi[18] + Gj[18]) * Y1 - ((Gi[12] + Gj[12]) * e0 + (Gi[13] + Gj[13]) * e1 + (Gi[14] + Gj[14]) * e2);
      const double z2 = (Gi[18] + Gj[18]) * Y2 - ((Gi[15] + Gj[15]) * e0 + (Gi[16] + Gj[16]) * e1 + (Gi[17] + Gj[17]) * e2);
      const double il = ilen[b];
      const double c = wv[b] * mu[b];
      if constexpr (vector_form) {
        f0 += c * (t0 + z0 * il);  // c z / |xi|
        f1 += c * (t1 + z1 * il);
        f2 += c * (t2 + z2 * il);
      } else {
        const double st = (z0 * e0 + z1 * e1 + z2 * e2) * il * il * il;  // (xi . z) / |xi|^3 along xi
        f0 += c * (t0 + st * e0);
        f1 += c * (t1 + st * e1);
        f2 += c * (t2 + st * e2);
      }
    }
    f[3 * i] = f0;
    f[3 * i + 1] = f1;
    f[3 * i + 2] = f2;
  }
}

template void correspondence_forces<true>(std::size_t, const std::size_t*, const std::int32_t*, const double*,
                                          const double*, const double*, const double*, const double*, const double*,
                                          const int*, double*);
template void correspondence_forces<false>(std::size_t, const std::size_t*, const std::int32_t*, const double*,
                                           const double*, const double*, const double*, const double*, const double*,
                                           const int*, double*);

}  // namespace tfsi::pd::kernels
