#include <onsac/nn/ensemble.hpp>
#include <onsac/nn/gemm.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

namespace nn = onsac::nn;
using nn::Index;
using nn::Matrix;
namespace t = onsac::nn::test;

namespace {

nn::MlpSpec critic(Index in, std::vector<Index> hidden, Index out, bool ln) {
  nn::MlpSpec s;
  s.input_dim = in;
  s.hidden = std::move(hidden);
  s.output_dim = out;
  s.layer_norm = ln;
  return s;
}

// Fused ensemble forward = K separate MLP forwards (bitwise with the FMA-chain kernels: each
// output element is the same sequence of operations), and likewise the parameter gradients.
TEST(Ensemble, FusedForwardAndGradientsEqualSeparateMlps) {
  const bool exact = nn::gemm::exact_fma_chain();
  onsac::Rng rng(1);
  for (bool ln : {true, false}) {
    const auto spec = critic(14, {256, 256}, 1, ln);
    const Index K = 5, B = 100;
    nn::Ensemble<float> ens(spec, K);
    ens.init(rng);
    t::randomize(ens.params(), rng, 0.05);  // perturb biases / LayerNorm parameters too
    const Matrix<float> X = t::random_matrix<float>(14, B, rng),
                        dQ = t::random_matrix<float>(K, B, rng);
    const Matrix<float> Q = ens.forward(X);
    Matrix<float> dX(14, B);
    ens.backward(dQ, nn::GradMode::overwrite, dX);
    Matrix<float> dX_sum = Matrix<float>::Zero(14, B);
    for (Index k = 0; k < K; ++k) {
      nn::Mlp<float> m(spec), g(spec);
      ens.get_member(k, m);
      ens.get_member_grads(k, g);
      const Matrix<float> q = m.forward(X);
      Matrix<float> dxk(14, B);
      m.backward(dQ.row(k), nn::GradMode::overwrite, dxk);
      dX_sum += dxk;
      if (exact) {
        EXPECT_EQ(q, Q.row(k)) << "member " << k;
        EXPECT_TRUE(std::equal(m.grads().begin(), m.grads().end(), g.grads().begin())) << k;
      } else {
        EXPECT_LT((q - Q.row(k)).cwiseAbs().maxCoeff(), 1e-5f);
        EXPECT_LT(t::relative_error(g.grads(), m.grads()), 1e-5);
      }
    }
    // The input gradient sums the members (one product over K*H, so only close, not bitwise).
    EXPECT_LT(t::relative_error(dX.reshaped(), dX_sum.reshaped()), 1e-5);
  }
}

TEST(Ensemble, GradientsMatchFiniteDifferences) {
  onsac::Rng rng(2);
  for (bool ln : {false, true}) {
    for (auto hidden : {std::vector<Index>{6, 5}, std::vector<Index>{}, std::vector<Index>{19}}) {
      const auto spec = critic(4, hidden, 2, ln);
      const Index K = 3, B = 6;
      nn::Ensemble<double> ens(spec, K);
      ens.init(rng);
      t::randomize(ens.params(), rng, 0.6);
      Matrix<double> X = t::random_matrix<double>(4, B, rng),
                     C = t::random_matrix<double>(K * 2, B, rng);
      auto loss = [&] { return t::probe(C, ens.forward(X)); };
      loss();
      Matrix<double> dX(4, B);
      ens.backward(C, nn::GradMode::overwrite, dX);
      const std::vector<double> g(ens.grads().begin(), ens.grads().end());
      const auto fd = t::numeric_gradient(ens.params(), loss, 1e-6);
      EXPECT_LT(t::relative_error(g, fd), 1e-6) << "ln=" << ln << " hidden=" << hidden.size();
      EXPECT_GT(t::max_abs(fd), 1e-3);
      EXPECT_LT(t::relative_error(dX.reshaped(), t::numeric_gradient(t::span_of(X), loss, 1e-6)),
                1e-6);
    }
  }
}

TEST(Ensemble, FloatGradientsAgreeWithDoubleFiniteDifferences) {
  onsac::Rng rng(3);
  const auto spec = critic(5, {12, 9}, 1, true);
  const Index K = 4, B = 7;
  nn::Ensemble<float> f(spec, K);
  f.init(rng);
  nn::Ensemble<double> d(spec, K);
  for (std::size_t i = 0; i < f.params().size(); ++i) d.params()[i] = f.params()[i];
  const Matrix<float> Xf = t::random_matrix<float>(5, B, rng),
                      Cf = t::random_matrix<float>(K, B, rng);
  Matrix<double> X = Xf.cast<double>(), C = Cf.cast<double>();
  auto loss = [&] { return t::probe(C, d.forward(X)); };
  const auto fd = t::numeric_gradient(d.params(), loss, 1e-6);
  Matrix<float> dXf(5, B);
  f.forward(Xf);
  f.backward(Cf, nn::GradMode::overwrite, dXf);
  EXPECT_LT(t::relative_error(f.grads(), fd), 2e-4);
  EXPECT_LT(t::relative_error(dXf.reshaped(), t::numeric_gradient(t::span_of(X), loss, 1e-6)),
            2e-4);
}

TEST(Ensemble, MembersInitialiseLikeSuccessiveMlps) {
  const auto spec = critic(7, {32, 32}, 1, true);
  nn::Ensemble<float> ens(spec, 3);
  onsac::Rng a(5), b(5);
  ens.init(a);
  for (Index k = 0; k < 3; ++k) {
    nn::Mlp<float> m(spec), e(spec);
    m.init(b);
    ens.get_member(k, e);
    EXPECT_TRUE(std::equal(m.params().begin(), m.params().end(), e.params().begin())) << k;
  }
  EXPECT_TRUE(a == b);
  EXPECT_EQ(ens.num_params(), 3 * nn::Mlp<float>::num_params(spec));
  // set_member writes back
  nn::Mlp<float> m(spec);
  onsac::Rng c(6);
  m.init(c);
  ens.set_member(1, m);
  nn::Mlp<float> e(spec);
  ens.get_member(1, e);
  EXPECT_TRUE(std::equal(m.params().begin(), m.params().end(), e.params().begin()));
}

// The critic step's path: one forward over [(s,a) | (s',a')], targets from the second half,
// backward over the first half only.
TEST(Ensemble, SelfBootstrapLossAndPrefixBackward) {
  onsac::Rng rng(7);
  const auto spec = critic(6, {24, 24}, 1, true);
  const Index K = 5, B = 16;
  nn::Ensemble<double> ens(spec, K);
  ens.init(rng);
  const Matrix<double> S = t::random_matrix<double>(6, B, rng),
                       S2 = t::random_matrix<double>(6, B, rng);
  Matrix<double> X(6, 2 * B);
  X << S, S2;
  Matrix<double> r = t::random_matrix<double>(1, B, rng), m = Matrix<double>::Ones(1, B),
                 lp = t::random_matrix<double>(1, B, rng);
  m(0, 3) = 0;
  const double gamma = 0.99, alpha = 0.2;
  const Matrix<double> Q = ens.forward(X);
  Matrix<double> dQ(K, B);
  std::vector<double> losses(K);
  nn::self_bootstrap_mse<double>(Q, r, m, lp, gamma, alpha, dQ, losses);
  ens.backward(dQ);
  const std::vector<double> g(ens.grads().begin(), ens.grads().end());
  // Independent: targets from a separate forward on S2 (held fixed), loss on S, finite differences.
  const Matrix<double> Qn = ens.forward(S2);
  Matrix<double> y(K, B);
  for (Index k = 0; k < K; ++k)
    for (Index j = 0; j < B; ++j)
      y(k, j) = r(0, j) + gamma * m(0, j) * (Qn(k, j) - alpha * lp(0, j));
  auto total = [&] {
    const Matrix<double> q = ens.forward(S);
    return (q - y).array().square().sum() / double(B);
  };
  const Matrix<double> q0 = ens.forward(S);
  for (Index k = 0; k < K; ++k)
    EXPECT_NEAR(losses[static_cast<std::size_t>(k)], (q0.row(k) - y.row(k)).squaredNorm() / B,
                1e-12);
  EXPECT_LT(t::relative_error(g, t::numeric_gradient(ens.params(), total, 1e-6)), 1e-6);
}

TEST(Ensemble, DeterministicAcrossThreadCounts) {
  onsac::Rng rng(8);
  const auto spec = critic(14, {256, 256}, 1, true);
  const Index K = 5, B = 512;
  const Matrix<float> X = t::random_matrix<float>(14, B, rng),
                      dQ = t::random_matrix<float>(K, 256, rng);
  Matrix<float> q0, dx0;
  std::vector<float> g0, gk0;
  // Both work splits, with 3 threads an uneven share of the members, and the critic step's
  // forward that keeps only the first 256 columns.
  for (const nn::WorkSplit split : {nn::WorkSplit::members, nn::WorkSplit::columns})
    for (int threads : {1, 2, 3, 4}) {
      nn::ThreadPool pool(threads);
      nn::Ensemble<float> ens(spec, K, &pool);
      onsac::Rng init(3);
      ens.init(init);
      const Matrix<float> q = ens.forward(X, -1, split);
      Matrix<float> dx(14, 256);
      ens.backward(dQ, nn::GradMode::overwrite, dx);
      const std::vector<float> g(ens.grads().begin(), ens.grads().end());
      ens.forward(X, 256, split);
      ens.backward(dQ);
      const std::vector<float> gk(ens.grads().begin(), ens.grads().end());
      const std::string where =
          std::to_string(threads) + " threads, split " + std::to_string(static_cast<int>(split));
      if (q0.size() == 0) {
        q0 = q;
        dx0 = dx;
        g0 = g;
        gk0 = gk;
      } else {
        EXPECT_EQ(q, q0) << where;
        EXPECT_EQ(dx, dx0) << where;
        EXPECT_EQ(g, g0) << where;
      }
      EXPECT_EQ(gk, gk0) << where;
    }
}

// forward(X, keep): the columns past keep run through the scratch; outputs and the gradients of
// the kept prefix are bitwise those of a plain forward, with and without LayerNorm, for one to
// three hidden layers and any thread count; a backward past the kept columns is refused.
TEST(Ensemble, ForwardKeepingAPrefixGivesTheSameOutputsAndGradients) {
  onsac::Rng rng(9);
  const Index K = 3, B = 160;
  const Matrix<float> X = t::random_matrix<float>(7, B, rng);
  for (bool ln : {true, false}) {
    for (const std::vector<Index>& hidden :
         {std::vector<Index>{40}, std::vector<Index>{40, 33}, std::vector<Index>{24, 40, 17}}) {
      const auto spec = critic(7, hidden, 2, ln);
      for (int threads : {1, 2}) {
        for (Index keep : {Index(64), Index(50), Index(0)}) {
          nn::ThreadPool pool(threads);
          nn::Ensemble<float> full(spec, K, &pool), part(spec, K, &pool);
          onsac::Rng i1(4), i2(4);
          full.init(i1);
          part.init(i2);
          const Index nb = keep;  // the prefix the caller asked to keep
          const Matrix<float> dQ = t::random_matrix<float>(K * 2, nb, rng);
          const Matrix<float> q_full = full.forward(X);
          const Matrix<float> q_part = part.forward(X, keep);
          EXPECT_EQ(q_part, q_full) << ln << " " << hidden.size() << " " << keep;
          Matrix<float> dx_full(7, nb), dx_part(7, nb);
          full.backward(dQ, nn::GradMode::overwrite, dx_full);
          part.backward(dQ, nn::GradMode::overwrite, dx_part);
          EXPECT_EQ(dx_part, dx_full);
          EXPECT_TRUE(std::equal(full.grads().begin(), full.grads().end(), part.grads().begin()));
          // Kept: the whole chunks covering the first keep columns (chunk width 32).
          const Index kept = (keep + 31) / 32 * 32;
          const Matrix<float> too_many = t::random_matrix<float>(K * 2, kept + 1, rng);
          EXPECT_THROW(part.backward(too_many), std::invalid_argument);
        }
      }
    }
  }
}

}  // namespace

namespace {

// The one-core critic step member by member (begin_members, forward_one, backward_one) against
// forward(X, keep) + backward(dY): the same output rows and gradients, bit for bit, with and
// without LayerNorm, for one to three hidden layers (widths that are no multiple of the 64-row
// gradient blocks or of the 16-float vectors, so that a fused layer-0 block of the whole-ensemble
// step spans two members), outputs of width 1 and 2, and kept prefixes of part of a chunk, whole
// chunks and every column. backward_one(k) reads only member k's rows of dY (the others are NaN
// here), and a normal step afterwards is unaffected.
TEST(Ensemble, MemberByMemberStepEqualsTheWholeStep) {
  onsac::Rng rng(10);
  const Index B = 160;
  const Matrix<float> X = t::random_matrix<float>(7, B, rng);
  for (bool ln : {true, false})
    for (const std::vector<Index>& hidden :
         {std::vector<Index>{40}, std::vector<Index>{72, 33}, std::vector<Index>{24, 40, 17}})
      for (Index out : {Index(1), Index(2)})
        for (Index K : {Index(1), Index(3)})
          for (Index keep : {Index(50), Index(64), B}) {
            const auto spec = critic(7, hidden, out, ln);
            const std::string where = std::to_string(ln) + " " + std::to_string(hidden.size()) +
                                      " out " + std::to_string(out) + " K " + std::to_string(K) +
                                      " keep " + std::to_string(keep);
            nn::Ensemble<float> whole(spec, K), solo(spec, K);
            onsac::Rng i1(5), i2(5);
            whole.init(i1);
            solo.init(i2);
            const Matrix<float> dQ = t::random_matrix<float>(K * out, keep, rng);
            const Matrix<float> q = whole.forward(X, keep);
            whole.backward(dQ);
            solo.begin_members(X, keep);
            for (Index k = 0; k < K; ++k) {
              const Matrix<float> qk = solo.forward_one(k);
              ASSERT_EQ(qk.rows(), out);
              EXPECT_EQ(qk, q.middleRows(k * out, out)) << where << " member " << k;
              Matrix<float> dk = Matrix<float>::Constant(K * out, keep, std::nanf(""));
              dk.middleRows(k * out, out) = dQ.middleRows(k * out, out);
              solo.backward_one(k, dk);
            }
            EXPECT_EQ(solo.output().leftCols(B), q) << where;
            EXPECT_TRUE(
                std::equal(whole.grads().begin(), whole.grads().end(), solo.grads().begin()))
                << where;
            // Back in the normal mode.
            const Matrix<float> q2 = solo.forward(X, keep);
            solo.backward(dQ);
            EXPECT_EQ(q2, q) << where;
            EXPECT_TRUE(
                std::equal(whole.grads().begin(), whole.grads().end(), solo.grads().begin()))
                << where;
          }
}

TEST(Ensemble, MemberByMemberStepRefusesMisuse) {
  onsac::Rng rng(11);
  const auto spec = critic(5, {24, 16}, 1, true);
  const Index K = 3, B = 40;
  const Matrix<float> X = t::random_matrix<float>(5, B, rng);
  const Matrix<float> dQ = t::random_matrix<float>(K, 32, rng);
  nn::Ensemble<float> ens(spec, K);
  onsac::Rng init(6);
  ens.init(init);
  EXPECT_THROW(ens.forward_one(0), std::logic_error);  // no begin_members
  ens.begin_members(X, 32);
  EXPECT_THROW(ens.forward_one(1), std::logic_error);       // out of order
  EXPECT_THROW(ens.backward_one(0, dQ), std::logic_error);  // before its forward
  ens.forward_one(0);
  EXPECT_THROW(ens.backward(dQ), std::logic_error);  // the whole-ensemble backward
  const Matrix<float> too_many = t::random_matrix<float>(K, 33, rng);
  EXPECT_THROW(ens.backward_one(0, too_many), std::invalid_argument);  // past the kept columns
  ens.backward_one(0, dQ);
  EXPECT_THROW(ens.backward_one(0, dQ), std::logic_error);  // member 0 is done
  // A normal forward ends the member-by-member step.
  ens.forward(X, 32);
  EXPECT_NO_THROW(ens.backward(dQ));

  // Two shares (here driven from one thread, in an order a real run could take).
  const Matrix<float> X2 = t::random_matrix<float>(5, 64, rng);
  ens.begin_members(X2, 32, 2);
  const auto& p0 = ens.member_parts(0);
  const auto& p1 = ens.member_parts(1);
  ASSERT_EQ(p0.size(), 2u);  // 3 critics x 1 chunk: critics 0, 1 | 2
  ASSERT_EQ(p1.size(), 1u);
  EXPECT_THROW(ens.forward_part(0, p0[1]), std::logic_error);  // not the share's next part
  EXPECT_THROW(ens.forward_part(1, p0[0]), std::logic_error);  // another share's part
  EXPECT_THROW(ens.forward_part(2, p0[0]), std::logic_error);  // no such share
  EXPECT_THROW(ens.member_parts(2), std::out_of_range);
  EXPECT_THROW(ens.backward_part(0, p0[0], dQ), std::logic_error);  // before its forward
  ens.forward_part(0, p0[0]);
  ens.forward_part(1, p1[0]);
  const Matrix<float> narrow = t::random_matrix<float>(K, 16, rng);
  EXPECT_THROW(ens.backward_part(0, p0[0], narrow), std::invalid_argument);  // not every column
  ens.backward_part(0, p0[0], dQ);
  ens.backward_part(1, p1[0], dQ);
  EXPECT_THROW(ens.end_members(dQ), std::logic_error);  // critic 1 not done
  ens.forward_part(0, p0[1]);
  ens.backward_part(0, p0[1], dQ);
  EXPECT_NO_THROW(ens.end_members(dQ));
  EXPECT_THROW(ens.end_members(dQ), std::logic_error);  // already ended
}

// The member-by-member step on two threads (two shares, a contiguous half of the (member, chunk)
// pairs each, so that a member can be split between them) against forward(X, keep) +
// backward(dY): the same outputs and gradients, bit for bit. X = [keep | keep] columns or the keep
// columns alone, keep whole chunks (members_shareable); K = 1 (the one member split), 2, 3 and 5
// (one member split), LayerNorm on and off, one and two hidden layers. Each share reads only its
// parts' rows and columns of dY until end_members.
TEST(Ensemble, MemberPartsOnTwoThreadsEqualTheWholeStep) {
  onsac::Rng rng(12);
  nn::ThreadPool pool(2);
  for (bool ln : {true, false})
    for (const std::vector<Index>& hidden : {std::vector<Index>{40}, std::vector<Index>{72, 33}})
      for (Index K : {Index(1), Index(2), Index(3), Index(5)})
        for (Index keep : {Index(64), Index(96)})
          for (Index cols : {2 * keep, keep}) {
            const auto spec = critic(7, hidden, 1, ln);
            const std::string where = std::to_string(ln) + " " + std::to_string(hidden.size()) +
                                      " K " + std::to_string(K) + " keep " + std::to_string(keep) +
                                      " cols " + std::to_string(cols);
            const Matrix<float> X = t::random_matrix<float>(7, cols, rng);
            nn::Ensemble<float> whole(spec, K), shared(spec, K, &pool);
            onsac::Rng i1(5), i2(5);
            whole.init(i1);
            shared.init(i2);
            const Matrix<float> dQ = t::random_matrix<float>(K, keep, rng);
            const Matrix<float> q = whole.forward(X, keep);
            whole.backward(dQ);
            ASSERT_TRUE(shared.members_shareable(X.cols(), keep, 2));
            shared.begin_members(X, keep, 2);
            Index parts = 0, split = 0;
            for (int s = 0; s < 2; ++s) parts += static_cast<Index>(shared.member_parts(s).size());
            for (int s = 0; s < 2; ++s)
              for (const auto& p : shared.member_parts(s)) split += !p.whole;
            EXPECT_EQ(parts, K + split / 2) << where;
            nn::parallel_for(&pool, 2, [&](Index t, int) {
              const int s = static_cast<int>(t);
              for (const auto& p : shared.member_parts(s)) {
                shared.forward_part(s, p);
                shared.backward_part(s, p, dQ);
              }
            });
            shared.end_members(dQ);
            EXPECT_EQ(shared.output(), q) << where;
            EXPECT_TRUE(
                std::equal(whole.grads().begin(), whole.grads().end(), shared.grads().begin()))
                << where;
          }
  // Not shareable: a kept prefix that is no whole number of chunks, or X not [keep | keep].
  nn::Ensemble<float> ens(critic(7, {40}, 1, true), 3, &pool);
  EXPECT_FALSE(ens.members_shareable(100, 50, 2));
  EXPECT_FALSE(ens.members_shareable(96, 64, 2));
  EXPECT_TRUE(ens.members_shareable(64, 64, 2));  // no bootstrap columns (target networks)
  EXPECT_TRUE(ens.members_shareable(100, 50, 1));
  const Matrix<float> X = t::random_matrix<float>(7, 100, rng);
  EXPECT_THROW(ens.begin_members(X, 50, 2), std::invalid_argument);
}

}  // namespace
