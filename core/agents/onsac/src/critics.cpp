#include <onsac/agents/onsac/critics.hpp>

#include <onsac/nn/parameters.hpp>

#include <stdexcept>

namespace onsac::agents {

Critics::Critics(const nn::MlpSpec& spec, int members, bool fused, nn::ThreadPool* pool)
    : spec_(spec), K_(members) {
  if (members < 1) throw std::invalid_argument("Critics: at least one critic");
  if (fused) {
    ensemble_ = std::make_unique<nn::Ensemble<float>>(spec, members, pool);
    n_ = static_cast<std::size_t>(ensemble_->num_params());
  } else {
    const auto p = static_cast<std::size_t>(nn::Mlp<float>::num_params(spec));
    n_ = p * static_cast<std::size_t>(members);
    params_.assign(n_, 0.0f);
    grads_.assign(n_, 0.0f);
    for (int k = 0; k < members; ++k) {
      const std::size_t off = p * static_cast<std::size_t>(k);
      mlps_.push_back(
          std::make_unique<nn::Mlp<float>>(spec, std::span<float>(params_.data() + off, p),
                                           std::span<float>(grads_.data() + off, p), pool));
    }
  }
}

float* Critics::params_ptr() const noexcept {
  return ensemble_ ? const_cast<float*>(ensemble_->params().data())
                   : const_cast<float*>(params_.data());
}
float* Critics::grads_ptr() const noexcept {
  return ensemble_ ? const_cast<float*>(ensemble_->grads().data())
                   : const_cast<float*>(grads_.data());
}

void Critics::init(Rng& rng) {
  if (ensemble_) {
    ensemble_->init(rng);
  } else {
    for (auto& m : mlps_) m->init(rng);
  }
}

void Critics::reserve(nn::Index cols) {
  if (ensemble_) {
    ensemble_->reserve(cols);
    return;
  }
  for (auto& m : mlps_) m->reserve(cols);
  if (out_.cols() < cols) {
    out_.resize(K_, cols);
    drow_.resize(1, cols);
    dx_.resize(spec_.input_dim, cols);
  }
}

nn::ConstMatrixMap<float> Critics::forward(const nn::ConstMatrixRef<float>& X, nn::Index keep,
                                           nn::WorkSplit split) {
  cols_ = X.cols();
  if (ensemble_) return ensemble_->forward(X, keep, split);
  reserve(cols_);
  for (int k = 0; k < K_; ++k)
    out_.row(k).head(cols_) = mlps_[static_cast<std::size_t>(k)]->forward(X, keep);
  return output();
}

void Critics::forward_member(int k, const nn::ConstMatrixRef<float>& X, nn::Index keep) {
  if (ensemble_) throw std::logic_error("Critics::forward_member needs the separate layout");
  cols_ = X.cols();
  reserve(cols_);
  out_.row(k).head(cols_) = mlps_[static_cast<std::size_t>(k)]->forward(X, keep);
}

bool Critics::members_shareable(nn::Index cols, nn::Index keep, int shares) const noexcept {
  return ensemble_ && ensemble_->members_shareable(cols, keep, shares);
}

void Critics::begin_members(const nn::ConstMatrixRef<float>& X, nn::Index keep, int shares) {
  if (!ensemble_) throw std::logic_error("Critics::begin_members needs the fused layout");
  cols_ = X.cols();
  ensemble_->begin_members(X, keep, shares);
}

const std::vector<Critics::MemberPart>& Critics::member_parts(int share) const {
  if (!ensemble_) throw std::logic_error("Critics::member_parts needs the fused layout");
  return ensemble_->member_parts(share);
}

void Critics::forward_part(int share, const MemberPart& p) {
  if (!ensemble_) throw std::logic_error("Critics::forward_part needs the fused layout");
  ensemble_->forward_part(share, p);
}

void Critics::backward_part(int share, const MemberPart& p, const nn::ConstMatrixRef<float>& dY) {
  if (!ensemble_) throw std::logic_error("Critics::backward_part needs the fused layout");
  ensemble_->backward_part(share, p, dY);
}

void Critics::end_members(const nn::ConstMatrixRef<float>& dY) {
  if (!ensemble_) throw std::logic_error("Critics::end_members needs the fused layout");
  ensemble_->end_members(dY);
}

void Critics::forward_one(int k) {
  if (!ensemble_) throw std::logic_error("Critics::forward_one needs the fused layout");
  ensemble_->forward_one(k);
}

void Critics::backward_one(int k, const nn::ConstMatrixRef<float>& dY) {
  if (!ensemble_) throw std::logic_error("Critics::backward_one needs the fused layout");
  ensemble_->backward_one(k, dY);
}

nn::ConstMatrixMap<float> Critics::output() const noexcept {
  if (ensemble_) return ensemble_->output();
  return {out_.data(), K_, cols_, Eigen::OuterStride<>(out_.outerStride())};
}

void Critics::backward(const nn::ConstMatrixRef<float>& dY) {
  if (ensemble_) {
    ensemble_->backward(dY, nn::GradMode::overwrite);
    return;
  }
  const nn::Index b = dY.cols();
  for (int k = 0; k < K_; ++k) {
    drow_.leftCols(b) = dY.row(k);
    mlps_[static_cast<std::size_t>(k)]->backward(drow_.leftCols(b), nn::GradMode::overwrite);
  }
}

void Critics::backward_input(const nn::ConstMatrixRef<float>& dY, nn::MatrixRef<float> dX) {
  if (ensemble_) {
    ensemble_->backward(dY, nn::GradMode::skip, dX);
    return;
  }
  const nn::Index b = dY.cols();
  for (int k = 0; k < K_; ++k) {
    drow_.leftCols(b) = dY.row(k);
    auto& m = *mlps_[static_cast<std::size_t>(k)];
    if (k == 0) {
      m.backward(drow_.leftCols(b), nn::GradMode::skip, dX);
    } else {
      m.backward(drow_.leftCols(b), nn::GradMode::skip, dx_.leftCols(b));
      dX += dx_.leftCols(b);
    }
  }
}

void Critics::get_member(int k, nn::Mlp<float>& out) const {
  if (ensemble_) {
    ensemble_->get_member(k, out);
  } else {
    out.set_params(mlps_[static_cast<std::size_t>(k)]->params());
  }
}

void Critics::get_member_grads(int k, std::span<float> out) const {
  if (ensemble_) {
    nn::Mlp<float> tmp(spec_);
    ensemble_->get_member_grads(k, tmp);
    nn::copy_params<float>(tmp.grads(), out);
  } else {
    nn::copy_params<float>(mlps_[static_cast<std::size_t>(k)]->grads(), out);
  }
}

void Critics::polyak_update(const Critics& source, float tau) {
  nn::polyak_update(params(), source.params(), tau);
}

void Critics::copy_params_from(const Critics& source) {
  nn::copy_params(source.params(), params());
}

}  // namespace onsac::agents
