#include <onsac/nn/mlp.hpp>

#include "nn_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

namespace nn = onsac::nn;
using nn::Index;
using nn::Matrix;
namespace t = onsac::nn::test;

namespace {

nn::MlpSpec make_spec(Index in, std::vector<Index> hidden, Index out, bool ln, double eps = 1e-6) {
  nn::MlpSpec s;
  s.input_dim = in;
  s.hidden = std::move(hidden);
  s.output_dim = out;
  s.layer_norm = ln;
  s.layer_norm_eps = eps;
  return s;
}

// An independent forward pass in double that reads the parameters from the flat buffer with the
// documented layout: per layer W (out x in, column-major), b, then gain and bias for LayerNorm.
Matrix<double> reference_forward(const nn::MlpSpec& s, std::span<const double> p,
                                 const Matrix<double>& X) {
  Index off = 0;
  Matrix<double> h = X;
  for (Index l = 0; l < s.num_layers(); ++l) {
    const Index in = s.layer_in(l), out = s.layer_out(l);
    const Eigen::Map<const Matrix<double>> W(p.data() + off, out, in);
    off += out * in;
    const Eigen::Map<const Eigen::VectorXd> b(p.data() + off, out);
    off += out;
    Matrix<double> z = (W * h).colwise() + b;
    if (s.layer_hidden(l)) {
      if (s.layer_norm) {
        const Eigen::Map<const Eigen::VectorXd> g(p.data() + off, out),
            beta(p.data() + off + out, out);
        off += 2 * out;
        for (Index j = 0; j < z.cols(); ++j) {
          const double mean = z.col(j).mean();
          const double var = (z.col(j).array() - mean).square().mean();
          z.col(j) = (g.array() * (z.col(j).array() - mean) / std::sqrt(var + s.layer_norm_eps) +
                      beta.array())
                         .matrix();
        }
      }
      h = z.array().tanh().matrix();
    } else {
      h = z;
    }
  }
  EXPECT_EQ(off, static_cast<Index>(p.size()));
  return h;
}

struct Arch {
  Index in;
  std::vector<Index> hidden;
  Index out;
  bool ln;
};
const std::vector<Arch> kArchs = {{5, {7, 6}, 3, false},
                                  {5, {7, 6}, 3, true},
                                  {3, {}, 2, false},
                                  {4, {33}, 1, true},
                                  {2, {17, 3, 9}, 4, true}};

TEST(Mlp, ForwardMatchesIndependentReferenceAndLayout) {
  onsac::Rng rng(1);
  for (const Arch& a : kArchs) {
    const auto spec = make_spec(a.in, a.hidden, a.out, a.ln);
    nn::Mlp<double> net(spec);
    t::randomize(net.params(), rng, 0.7);
    const Matrix<double> X = t::random_matrix<double>(a.in, 6, rng);
    const Matrix<double> Y = net.forward(X);
    EXPECT_LT((Y - reference_forward(spec, net.params(), X)).cwiseAbs().maxCoeff(), 1e-12);
    // float forward against the double reference of the rounded parameters
    nn::Mlp<float> f(spec);
    for (std::size_t i = 0; i < f.params().size(); ++i) f.params()[i] = float(net.params()[i]);
    std::vector<double> pd(f.params().begin(), f.params().end());
    const Matrix<float> Xf = X.cast<float>();
    EXPECT_LT((f.forward(Xf).cast<double>() - reference_forward(spec, pd, Xf.cast<double>()))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-5);
  }
}

TEST(Mlp, ParameterAndInputGradientsMatchFiniteDifferences) {
  onsac::Rng rng(2);
  for (const Arch& a : kArchs) {
    const auto spec = make_spec(a.in, a.hidden, a.out, a.ln);
    const Index B = 5;
    nn::Mlp<double> net(spec);
    net.init(rng);
    t::randomize(net.params(), rng, 0.5);  // non-trivial biases and LayerNorm parameters
    Matrix<double> X = t::random_matrix<double>(a.in, B, rng),
                   C = t::random_matrix<double>(a.out, B, rng);
    auto loss = [&] { return t::probe(C, net.forward(X)); };
    loss();
    Matrix<double> dX(a.in, B);
    net.backward(C, nn::GradMode::overwrite, dX);
    const std::vector<double> g(net.grads().begin(), net.grads().end());
    const auto fd = t::numeric_gradient(net.params(), loss, 1e-6);
    EXPECT_LT(t::relative_error(g, fd), 1e-6) << "ln=" << a.ln << " layers=" << a.hidden.size();
    EXPECT_GT(t::max_abs(fd), 1e-3);
    EXPECT_LT(t::relative_error(dX.reshaped(), t::numeric_gradient(t::span_of(X), loss, 1e-6)),
              1e-6);

    // float backward vs. the double finite differences of the same (rounded) parameters
    nn::Mlp<float> f(spec);
    for (std::size_t i = 0; i < f.params().size(); ++i) f.params()[i] = float(net.params()[i]);
    for (std::size_t i = 0; i < f.params().size(); ++i) net.params()[i] = double(f.params()[i]);
    const Matrix<float> Xf = X.cast<float>(), Cf = C.cast<float>();
    X = Xf.cast<double>();
    C = Cf.cast<double>();
    const auto fd2 = t::numeric_gradient(net.params(), loss, 1e-6);
    f.forward(Xf);
    f.backward(Cf);
    EXPECT_LT(t::relative_error(f.grads(), fd2), 2e-4) << "float, ln=" << a.ln;
  }
}

TEST(Mlp, InitIsOrthogonalWithGainsAndZeroBiases) {
  auto spec = make_spec(14, {256, 256}, 6, true);
  spec.output_gain = 0.01;
  nn::Mlp<float> net(spec);
  onsac::Rng rng(3);
  net.init(rng);
  for (Index l = 0; l < 3; ++l) {
    const Matrix<double> W = net.weight(l).cast<double>();
    const double g = l < 2 ? std::sqrt(2.0) : 0.01;
    const Matrix<double> G = W.rows() <= W.cols() ? Matrix<double>(W * W.transpose())
                                                  : Matrix<double>(W.transpose() * W);
    EXPECT_LT((G - g * g * Matrix<double>::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff(),
              2e-6 * g * g * 256);
    EXPECT_EQ(net.bias(l).cwiseAbs().maxCoeff(), 0.f);
    if (l < 2) {
      EXPECT_EQ(net.ln_gain(l), Eigen::VectorXf::Ones(256));
      EXPECT_EQ(net.ln_bias(l).cwiseAbs().maxCoeff(), 0.f);
    } else {
      EXPECT_EQ(net.ln_gain(l).size(), 0);
    }
  }
  // the same seed gives the same bits
  nn::Mlp<float> again(spec);
  onsac::Rng rng2(3);
  again.init(rng2);
  EXPECT_TRUE(std::equal(net.params().begin(), net.params().end(), again.params().begin()));
}

TEST(Mlp, BackwardOnAPrefixOfTheBatchEqualsASmallerBatch) {
  onsac::Rng rng(4);
  const auto spec = make_spec(9, {40, 33}, 2, true);
  nn::Mlp<float> net(spec);
  net.init(rng);
  const Matrix<float> X = t::random_matrix<float>(9, 30, rng),
                      C = t::random_matrix<float>(2, 12, rng);
  net.forward(X);
  Matrix<float> dX(9, 12);
  net.backward(C, nn::GradMode::overwrite, dX);
  const std::vector<float> g(net.grads().begin(), net.grads().end());
  const Matrix<float> X12 = X.leftCols(12);
  net.forward(X12);
  Matrix<float> dX12(9, 12);
  net.backward(C, nn::GradMode::overwrite, dX12);
  EXPECT_TRUE(std::equal(g.begin(), g.end(), net.grads().begin()));
  EXPECT_EQ(dX, dX12);
}

TEST(Mlp, GradModesOverwriteAccumulateSkip) {
  onsac::Rng rng(5);
  const auto spec = make_spec(6, {20}, 3, true);
  nn::Mlp<double> net(spec);
  net.init(rng);
  const Matrix<double> X = t::random_matrix<double>(6, 8, rng),
                       C = t::random_matrix<double>(3, 8, rng);
  net.forward(X);
  net.backward(C);
  const std::vector<double> g(net.grads().begin(), net.grads().end());
  net.backward(C, nn::GradMode::accumulate);
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(net.grads()[i], 2 * g[i], 1e-12);
  Matrix<double> dX(6, 8), dX_full(6, 8);
  net.backward(C, nn::GradMode::skip, dX);  // input gradient only
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(net.grads()[i], 2 * g[i], 1e-12);
  EXPECT_GT(dX.cwiseAbs().maxCoeff(), 1e-6);
  // ... the same input gradient as a backward that also writes the parameter gradients
  // (finite-difference checked in ParameterAndInputGradientsMatchFiniteDifferences)
  {
    nn::Mlp<double> twin(spec);
    twin.copy_params_from(net);
    twin.forward(X);
    twin.backward(C, nn::GradMode::overwrite, dX_full);
    EXPECT_EQ(dX, dX_full);
  }
  net.zero_grad();
  EXPECT_EQ(t::max_abs(net.grads()), 0.0);
  // Chunks of the batch accumulated = the whole batch.
  net.forward(X.leftCols(5));
  net.backward(C.leftCols(5));
  net.forward(X.rightCols(3));
  net.backward(C.rightCols(3), nn::GradMode::accumulate);
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(net.grads()[i], g[i], 1e-12);
}

// Bitwise the same outputs and gradients with no pool, 1, 2 or 3 threads. Across chunk widths the
// outputs, input gradients and weight gradients are bitwise equal too; only the LayerNorm gain and
// bias gradients (summed per chunk, then over chunks) round differently.
TEST(Mlp, DeterministicAcrossThreadCountsAndChunks) {
  onsac::Rng rng(6);
  const auto spec = make_spec(11, {256, 256}, 6, true);
  const Matrix<float> X = t::random_matrix<float>(11, 301, rng),
                      C = t::random_matrix<float>(6, 301, rng);
  struct Result {
    Matrix<float> y, dx;
    std::vector<float> g;
  };
  std::vector<Result> by_chunk;
  for (Index chunk : {32, 7}) {
    std::optional<Result> ref;
    for (int threads : {0, 1, 2, 3}) {
      std::unique_ptr<nn::ThreadPool> pool =
          threads ? std::make_unique<nn::ThreadPool>(threads) : nullptr;
      nn::Mlp<float> net(spec, pool.get());
      net.set_chunk_cols(chunk);
      onsac::Rng init(99);
      net.init(init);
      Result r;
      r.y = net.forward(X);
      r.dx.resize(11, 301);
      net.backward(C, nn::GradMode::overwrite, r.dx);
      r.g.assign(net.grads().begin(), net.grads().end());
      if (!ref) {
        ref = r;
        continue;
      }
      EXPECT_EQ(r.y, ref->y) << threads << " threads, chunk " << chunk;
      EXPECT_EQ(r.dx, ref->dx) << threads << " threads, chunk " << chunk;
      EXPECT_EQ(r.g, ref->g) << threads << " threads, chunk " << chunk;
    }
    by_chunk.push_back(*ref);
  }
  EXPECT_EQ(by_chunk[0].y, by_chunk[1].y);
  EXPECT_EQ(by_chunk[0].dx, by_chunk[1].dx);
  EXPECT_LT(t::relative_error(by_chunk[1].g, by_chunk[0].g), 1e-5);
  // Weight matrices' gradients are bitwise equal: check layer 1's W block explicitly.
  const Index off_w1 = 256 * 11 + 256 + 2 * 256;  // W0, b0, gain0, beta0 precede W1
  for (Index i = 0; i < 256 * 256; ++i)
    ASSERT_EQ(by_chunk[0].g[static_cast<std::size_t>(off_w1 + i)],
              by_chunk[1].g[static_cast<std::size_t>(off_w1 + i)]);
}

TEST(Mlp, ParameterCopiesPolyakAndExternalStorage) {
  onsac::Rng rng(7);
  const auto spec = make_spec(4, {8}, 2, false);
  EXPECT_EQ(nn::Mlp<float>::num_params(spec), 8 * 4 + 8 + 2 * 8 + 2);
  nn::Mlp<float> a(spec), b(spec);
  a.init(rng);
  b.init(rng);
  std::vector<float> saved(a.params().size());
  a.get_params(saved);
  const std::vector<float> bp(b.params().begin(), b.params().end());
  a.polyak_update(b, 0.25f);
  for (std::size_t i = 0; i < saved.size(); ++i)
    EXPECT_NEAR(a.params()[i], 0.75 * saved[i] + 0.25 * bp[i], 1e-6);
  a.set_params(saved);
  EXPECT_TRUE(std::equal(saved.begin(), saved.end(), a.params().begin()));
  b.copy_params_from(a);
  EXPECT_TRUE(std::equal(saved.begin(), saved.end(), b.params().begin()));
  // external storage: the network reads and writes the caller's buffers
  std::vector<float> ps(saved), gs(saved.size(), 0.f);
  nn::Mlp<float> ext(spec, ps, gs);
  const Matrix<float> X = t::random_matrix<float>(4, 3, rng);
  EXPECT_EQ(Matrix<float>(ext.forward(X)), Matrix<float>(a.forward(X)));
  ext.backward(Matrix<float>::Ones(2, 3));
  a.backward(Matrix<float>::Ones(2, 3));  // the same network, its own storage
  EXPECT_GT(t::max_abs(gs), 0.0);
  EXPECT_TRUE(std::equal(gs.begin(), gs.end(), a.grads().begin()));
  EXPECT_THROW(nn::Mlp<float>(spec, std::span<float>(ps).first(3), gs), std::invalid_argument);
}

TEST(Mlp, RejectsMismatchedShapes) {
  const auto spec = make_spec(4, {8}, 2, false);
  nn::Mlp<float> net(spec);
  EXPECT_THROW(net.forward(Matrix<float>::Zero(5, 3)), std::invalid_argument);
  net.forward(Matrix<float>::Zero(4, 3));
  EXPECT_THROW(net.backward(Matrix<float>::Zero(2, 4)), std::invalid_argument);
  EXPECT_THROW(net.backward(Matrix<float>::Zero(3, 3)), std::invalid_argument);
  EXPECT_THROW(nn::Mlp<float>(make_spec(0, {8}, 2, false)), std::invalid_argument);
}

}  // namespace
