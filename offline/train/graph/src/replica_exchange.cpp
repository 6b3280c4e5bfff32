// Several processes: every rank sends its replicas' gradients, batch statistics and losses and
// receives everyone's, so reduce_gradients() and apply_step() then see all R replicas exactly
// as one process would have computed them.

#include <cstring>
#include <string>
#include <vector>

#include "mixsup/train/dist/gradient_exchange.hpp"
#include "mixsup/train/graph_trainer.hpp"

#include "replica.hpp"

namespace mixsup::train {
namespace {

// One replica's block: loss and has_forward (as doubles), then per batch-norm layer the rows
// (a double: exact far beyond any batch) and the float mean and var, then every trainable
// parameter's gradient. Raw bytes, so the floats arrive with the bits they left with.
class BlockWriter {
 public:
  explicit BlockWriter(std::span<std::byte> out) : out_(out) {}
  template <typename T>
  void put(std::span<const T> v) {
    check(v.size_bytes());
    std::memcpy(out_.data() + at_, v.data(), v.size_bytes());
    at_ += v.size_bytes();
  }
  void put(double v) { put(std::span<const double>(&v, 1)); }
  void zeros(std::size_t bytes) {
    check(bytes);
    std::memset(out_.data() + at_, 0, bytes);
    at_ += bytes;
  }
  [[nodiscard]] std::size_t used() const noexcept { return at_; }

 private:
  void check(std::size_t bytes) const {
    if (at_ + bytes > out_.size()) {
      throw TrainError("graph trainer: a replica block over its " + std::to_string(out_.size()) +
                       " bytes");
    }
  }
  std::span<std::byte> out_;
  std::size_t at_ = 0;
};

class BlockReader {
 public:
  explicit BlockReader(std::span<const std::byte> in) : in_(in) {}
  template <typename T>
  void get(std::span<T> v) {
    if (at_ + v.size_bytes() > in_.size()) {
      throw TrainError("graph trainer: a received replica block is short");
    }
    std::memcpy(v.data(), in_.data() + at_, v.size_bytes());
    at_ += v.size_bytes();
  }
  double get() {
    double v = 0.0;
    get(std::span<double>(&v, 1));
    return v;
  }

 private:
  std::span<const std::byte> in_;
  std::size_t at_ = 0;
};

}  // namespace

void GraphTrainer::share_replicas(std::span<double> losses) {
  const std::vector<nn::Node>& nodes = graph_.nodes();
  std::size_t block = 2 * sizeof(double);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (layer_[i].gamma >= 0) {
      const std::size_t c = params_[static_cast<std::size_t>(layer_[i].mean)].value.size();
      block += sizeof(double) + 2 * c * sizeof(float);
    }
  }
  for (const int p : trainable_) {
    block += params_[static_cast<std::size_t>(p)].value.size() * sizeof(float);
  }
  const auto local = static_cast<std::size_t>(local_count_);
  std::vector<std::byte>& mine = sent_;
  mine.resize(block * local);
  for (std::size_t j = 0; j < local; ++j) {
    const std::size_t r = static_cast<std::size_t>(first_local_) + j;
    const Replica& rep = *replicas_[r];
    BlockWriter w(std::span<std::byte>(mine).subspan(j * block, block));
    w.put(losses[r]);
    w.put(rep.has_forward ? 1.0 : 0.0);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (layer_[i].gamma < 0) {
        continue;
      }
      const std::size_t c = params_[static_cast<std::size_t>(layer_[i].mean)].value.size();
      if (!rep.has_forward) {
        w.zeros(sizeof(double) + 2 * c * sizeof(float));
        continue;
      }
      w.put(static_cast<double>(rep.plans[i].output.rows()));
      w.put(std::span<const float>(rep.mean[i].span().data(), c));
      w.put(std::span<const float>(rep.var[i].span().data(), c));
    }
    for (const int p : trainable_) {
      w.put(std::span<const float>(rep.param_grad[static_cast<std::size_t>(p)]));
    }
  }
  std::vector<std::byte>& all = received_;
  all.resize(mine.size() * static_cast<std::size_t>(exchange_->size()));
  exchange_->allgather(mine, all);
  // Rank k's blocks are replicas k * local ... (k + 1) * local - 1: global replica order.
  for (std::size_t r = 0; r < replicas_.size(); ++r) {
    Replica& rep = *replicas_[r];
    if (!rep.remote) {
      continue;
    }
    BlockReader in(std::span<const std::byte>(all).subspan(r * block, block));
    losses[r] = in.get();
    rep.has_forward = in.get() != 0.0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (layer_[i].gamma < 0) {
        continue;
      }
      const std::size_t c = params_[static_cast<std::size_t>(layer_[i].mean)].value.size();
      rep.remote_rows[i] = in.get();
      detail::ensure(rep.mean[i], c);
      detail::ensure(rep.var[i], c);
      in.get(std::span<float>(rep.mean[i].span().data(), c));
      in.get(std::span<float>(rep.var[i].span().data(), c));
    }
    for (const int p : trainable_) {
      in.get(std::span<float>(rep.param_grad[static_cast<std::size_t>(p)]));
    }
  }
}

}  // namespace mixsup::train
