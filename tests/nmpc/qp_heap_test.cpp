// The QP solver must not read memory it never wrote: this executable replaces the global
// operator new so that every allocation starts as NaN bytes (as reused heap may), and a
// solver built on that heap must give the answer of one built on a zeroed heap. Before
// the workspace was zeroed, stage 0's never-written step multiplier was checked for
// finiteness, and the solve failed or not depending on what the heap held before.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>

#include "gust/nmpc/ocp_qp.hpp"

namespace {
std::atomic<int> g_fill{0};  // the byte new'd memory is filled with (0: zeroed)
}

void* operator new(std::size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  std::memset(p, g_fill.load(), n);
  return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace gust::nmpc {
namespace {

constexpr int kNx = 4, kNu = 2, kNc = 2, kN = 8;
using Qp = OcpQp<kNx, kNu, kNc, kN>;

Qp tracking_qp() {
  Qp qp;
  qp.x0 << 1.0, -0.5, 0.2, 0.0;
  for (auto& s : qp.stage) {
    s.A.setIdentity();
    s.A(0, 2) = s.A(1, 3) = 0.1;
    s.B.setZero();
    s.B(2, 0) = s.B(3, 1) = 0.1;
    s.Q.setIdentity();
    s.R = 0.1 * Eigen::Matrix2d::Identity();
    s.u_lower.setConstant(-1.0);
    s.u_upper.setConstant(1.0);
    s.nc = 1;
    s.C.setZero();
    s.C(0, 0) = 1.0;  // x <= 0.8, soft
    s.d[0] = 0.8;
    s.d_weight[0] = 100.0;
  }
  return qp;
}

QpSummary solve_on_heap_filled_with(int byte, OcpQpSolution<kNx, kNu, kNc, kN>* sol) {
  g_fill = byte;
  OcpQpSolver<kNx, kNu, kNc, kN> solver;  // its workspace is new'd here
  g_fill = 0;
  return solver.solve(tracking_qp(), sol);
}

TEST(OcpQpSolverHeap, TheAnswerDoesNotDependOnWhatTheHeapHeld) {
  OcpQpSolution<kNx, kNu, kNc, kN> clean, poisoned;
  const QpSummary a = solve_on_heap_filled_with(0, &clean);
  const QpSummary b = solve_on_heap_filled_with(0xff, &poisoned);  // 0xff..: NaN doubles
  ASSERT_EQ(a.termination, QpTermination::kConverged);
  EXPECT_EQ(b.termination, QpTermination::kConverged);
  EXPECT_EQ(a.iterations, b.iterations);
  for (int k = 0; k < kN; ++k) EXPECT_EQ(clean.u[k], poisoned.u[k]) << "stage " << k;
  for (int k = 0; k <= kN; ++k) EXPECT_EQ(clean.x[k], poisoned.x[k]) << "stage " << k;
}

}  // namespace
}  // namespace gust::nmpc
