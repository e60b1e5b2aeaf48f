// Plain-text dump of an OCP QP and its solution, so any other QP solver can be run on
// exactly the problems the NMPC solves. Format (whitespace separated, one item a line,
// matrices row-major, "inf"/"-inf" for absent bounds):
//   gust_ocp_qp 1
//   N <N> nx <nx> nu <nu>
//   x0 <nx values>
//   stage <k>                       (k = 0..N)
//   A <nx*nx>  B <nx*nu>  b <nx>    (k < N; x_{k+1} = A x_k + B u_k + b)
//   Q <nx*nx>  S <nu*nx>  R <nu*nu>  q <nx>  r <nu>
//                                   (cost 1/2 x'Qx + u'Sx + 1/2 u'Ru + q'x + r'u)
//   u_lower <nu>  u_upper <nu>      (hard; k < N)
//   x_lower <nx>  x_upper <nx>  x_weight <nx>   (soft, exact L1 weight; k >= 1)
//   nc <m>  C <m*nx>  D <m*nu>  d_upper <m>  d_weight <m>   (C x + D u <= d + s, s >= 0)
//   solution
//   objective <value>
//   x <k> <nx>  (k = 0..N)   u <k> <nu>  (k = 0..N-1)
#pragma once

#include <iomanip>
#include <ostream>

#include "gust/nmpc/ocp_qp.hpp"

namespace gust::nmpc {

template <int NX, int NU, int NC, int N>
void write_ocp_qp(std::ostream& os, const OcpQp<NX, NU, NC, N>& qp,
                  const OcpQpSolution<NX, NU, NC, N>* sol) {
  os << std::setprecision(17);
  auto mat = [&os](const char* name, const auto& m, int rows) {
    os << name;
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < m.cols(); ++j) os << ' ' << m(i, j);
    os << '\n';
  };
  auto vec = [&os](const char* name, const auto& v, int n) {
    os << name;
    for (int i = 0; i < n; ++i) os << ' ' << v[i];
    os << '\n';
  };
  os << "gust_ocp_qp 1\nN " << N << " nx " << NX << " nu " << NU << '\n';
  vec("x0", qp.x0, NX);
  for (int k = 0; k <= N; ++k) {
    const auto& s = qp.stage[k];
    os << "stage " << k << '\n';
    if (k < N) {
      mat("A", s.A, NX);
      mat("B", s.B, NX);
      vec("b", s.b, NX);
    }
    mat("Q", s.Q, NX);
    mat("S", s.S, NU);
    mat("R", s.R, NU);
    vec("q", s.q, NX);
    vec("r", s.r, NU);
    if (k < N) {
      vec("u_lower", s.u_lower, NU);
      vec("u_upper", s.u_upper, NU);
    }
    if (k >= 1) {
      vec("x_lower", s.x_lower, NX);
      vec("x_upper", s.x_upper, NX);
      vec("x_weight", s.x_weight, NX);
    }
    os << "nc " << s.nc << '\n';
    mat("C", s.C, s.nc);
    mat("D", s.D, s.nc);
    vec("d_upper", s.d, s.nc);
    vec("d_weight", s.d_weight, s.nc);
  }
  if (sol) {
    os << "solution\nobjective " << sol->objective << '\n';
    for (int k = 0; k <= N; ++k) {
      os << "x " << k;
      for (int i = 0; i < NX; ++i) os << ' ' << sol->x[k][i];
      os << '\n';
    }
    for (int k = 0; k < N; ++k) {
      os << "u " << k;
      for (int i = 0; i < NU; ++i) os << ' ' << sol->u[k][i];
      os << '\n';
    }
  }
}

}  // namespace gust::nmpc
