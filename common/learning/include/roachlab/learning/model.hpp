// Dynamics models f(s, a [, conditioning]) -> normalised state change, with their normalisation
// statistics. Batched: state is state_dim x N, action action_dim x N, conditioning
// conditioning_dim x N (or x 1, then it is used for every column).
//
//   PlainModel              [s';a] (23) -> 500 ReLU -> 500 ReLU -> 24
//   ImageConditionedModel   [s';a] -> 200 ReLU = u;  e (6) -> 32 ReLU -> 32 ReLU -> 6 ReLU = v;
//                           vec(u v^T) (1200) -> 200 ReLU -> 24            (paper Fig. 3)
//   OneHotConditionedModel  the same with a 4-value one-hot terrain label in place of e
//
// s' is the state without its first `skipped_leading` rows (x, y, z). vec() is column-major:
// element (i, j) of u v^T is entry j * U + i of the fused layer's input, so column block j of
// the fused weight multiplies v_j * u (this is what fold() in folded.hpp relies on).
//
// Threading: with threads > 1, forward/backward split the batch's columns into 2 x threads
// contiguous chunks (>= 64 columns each) that std::thread workers take dynamically (Eigen runs
// single-threaded inside each chunk), so a thread slowed down by other load on the machine
// does not hold the batch up; each thread sums the weight gradients of its chunks and the
// threads' sums are added. Forward results do not depend on the thread count; gradients do
// only through the rounding of that sum (bit-for-bit reproducible with threads = 1).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "roachlab/learning/normalizer.hpp"
#include "roachlab/learning/types.hpp"

namespace roachlab::learning {

struct PlainModelSettings {
  StateLayout layout{};
  std::vector<int> hidden{500, 500};  // ReLU hidden layers (paper's code: 2 x 500)
  std::uint64_t seed = 1;             // Xavier-uniform initialisation seed
};

struct ConditionedModelSettings {
  StateLayout layout{};
  int conditioning_dim = 6;  // e: 5 projected image features + constant 1
  int state_hidden = 200;    // width of u
  std::vector<int> conditioning_hidden{32, 32};
  int conditioning_out = 6;  // width of v
  int fused_hidden = 200;    // layer after vec(u v^T)
  std::uint64_t seed = 1;
};

// Paper Fig. 3 with the sizes of its code.
struct ImageModelSettings : ConditionedModelSettings {};

// One-hot terrain label (4 terrains) in place of e. The paper's code used 250 units for the
// hidden layers of this model; the default here keeps the image model's 200 so the two are
// comparable (set state_hidden = fused_hidden = 250 to match that code).
struct OneHotModelSettings : ConditionedModelSettings {
  OneHotModelSettings() { conditioning_dim = 4; }
};

// Activations of one forward pass (layout private to each model; `output()` is the normalised
// prediction). Reused across calls: once it has seen a batch of N columns, another pass of N
// columns allocates nothing in our code (Eigen's GEMM still allocates its packing buffers).
struct ForwardCache {
  std::vector<Matrix> act;
  Eigen::Index cols = 0;
  const Matrix& output() const { return act.back(); }
};

// Scratch for backward(): per-layer deltas and per-thread gradient buffers.
struct BackwardScratch {
  std::vector<Matrix> delta;
  std::vector<LayerList> thread_grads;
};

// Preallocated buffers for the allocation-free batched predict().
struct PredictWorkspace {
  int threads = 1;
  Matrix input;  // normalised network input
  ForwardCache cache;
};

class DynamicsModel {
 public:
  virtual ~DynamicsModel() = default;

  ModelKind kind() const { return kind_; }
  const StateLayout& layout() const { return layout_; }
  int input_dim() const { return layout_.input_dim(); }
  int output_dim() const { return layout_.state_dim; }
  virtual int conditioning_dim() const = 0;  // 0 for the plain model

  const Normalizer& input_normalizer() const { return input_norm_; }
  const Normalizer& output_normalizer() const { return output_norm_; }
  // Throws std::invalid_argument if the dimensions are not input_dim() / output_dim().
  void set_normalizers(Normalizer input, Normalizer output);

  // Parameters, in a fixed model-specific order (see each model). Shapes must not be changed.
  LayerList& layers() { return layers_; }
  const LayerList& layers() const { return layers_; }
  std::size_t parameter_count() const;

  virtual std::unique_ptr<DynamicsModel> clone() const = 0;

  // ---- raw units -------------------------------------------------------------------------
  // Raw next-state change for raw state (state_dim x N), action (action_dim x N) and
  // conditioning (conditioning_dim x N or x 1; ignored, may be empty, for the plain model).
  Matrix predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
                 const ConstMatrixRef& conditioning = Matrix()) const;
  // Hot path for the MPC: writes delta (state_dim x N) using only `ws` (call reserve() once).
  void predict(const ConstMatrixRef& state, const ConstMatrixRef& action,
               const ConstMatrixRef& conditioning, MatrixRef delta, PredictWorkspace& ws) const;
  void reserve(PredictWorkspace& ws, Eigen::Index max_cols) const;

  // Normalised network input [s';a] (input_dim x N) from raw state and action.
  void normalize_input(const ConstMatrixRef& state, const ConstMatrixRef& action,
                       MatrixRef x) const;

  // ---- normalised space (training) -------------------------------------------------------
  // x: normalised input (input_dim x N). Result in cache.output() (output_dim x N).
  void forward(const ConstMatrixRef& x, const ConstMatrixRef& conditioning, ForwardCache& cache,
               int threads = 1) const;
  // Gradient of sum(d_output .* output) w.r.t. every parameter, given the cache of forward()
  // on the same x / conditioning (conditioning must have N columns here). grads is resized
  // to the layers' shapes and overwritten.
  void backward(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                const ForwardCache& cache, const ConstMatrixRef& d_output, LayerList& grads,
                BackwardScratch& scratch, int threads = 1) const;

  // Gradient w.r.t. the normalised input x (input_dim x N) of the backward() that filled
  // `scratch` with this d_output (its weight gradients are not needed for it); the conditioning
  // gets none. Multi-step training chains it through the predicted states.
  void input_gradient(const ConstMatrixRef& d_output, const BackwardScratch& scratch,
                      MatrixRef d_x) const;

  // ---- serialisation (format in model_io.hpp) --------------------------------------------
  std::vector<std::uint8_t> to_bytes() const;
  void save(const std::filesystem::path& path) const;

  // Architecture integers stored in the file (kind-specific).
  virtual std::vector<std::int32_t> architecture() const = 0;

 protected:
  DynamicsModel(ModelKind kind, StateLayout layout);
  DynamicsModel(const DynamicsModel&) = default;
  DynamicsModel(DynamicsModel&&) = default;
  DynamicsModel& operator=(const DynamicsModel&) = default;
  DynamicsModel& operator=(DynamicsModel&&) = default;

  // Shape the cache for n columns with the given conditioning column count.
  virtual void resize_cache(ForwardCache& cache, Eigen::Index n,
                            Eigen::Index conditioning_cols) const = 0;
  // Work shared by all columns, done once before the chunks (e.g. a broadcast conditioning).
  virtual void forward_prepare(const ConstMatrixRef& conditioning, ForwardCache& cache) const;
  virtual void forward_cols(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                            ForwardCache& cache, Eigen::Index c0, Eigen::Index n) const = 0;
  virtual void resize_scratch(BackwardScratch& scratch, Eigen::Index n) const = 0;
  virtual void backward_cols(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                             const ForwardCache& cache, const ConstMatrixRef& d_output,
                             BackwardScratch& scratch, LayerList& grads, Eigen::Index c0,
                             Eigen::Index n, bool accumulate) const = 0;
  void check_conditioning(const ConstMatrixRef& conditioning, Eigen::Index n) const;

  ModelKind kind_;
  StateLayout layout_;
  Normalizer input_norm_;
  Normalizer output_norm_;
  LayerList layers_;
};

// Layers: hidden layers in order, then the output layer.
class PlainModel final : public DynamicsModel {
 public:
  explicit PlainModel(const PlainModelSettings& settings = {});

  const PlainModelSettings& settings() const { return settings_; }
  int conditioning_dim() const override { return 0; }
  std::unique_ptr<DynamicsModel> clone() const override;
  std::vector<std::int32_t> architecture() const override;

  // Throw ModelFormatError (model_io.hpp), kWrongKind if the file holds another kind.
  static PlainModel from_bytes(const std::uint8_t* data, std::size_t size);
  static PlainModel load(const std::filesystem::path& path);

 protected:
  void resize_cache(ForwardCache& cache, Eigen::Index n, Eigen::Index cond_cols) const override;
  void forward_cols(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                    ForwardCache& cache, Eigen::Index c0, Eigen::Index n) const override;
  void resize_scratch(BackwardScratch& scratch, Eigen::Index n) const override;
  void backward_cols(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                     const ForwardCache& cache, const ConstMatrixRef& d_output,
                     BackwardScratch& scratch, LayerList& grads, Eigen::Index c0, Eigen::Index n,
                     bool accumulate) const override;

 private:
  PlainModelSettings settings_;
};

// Layers: [0] state layer (-> u), [1 .. k] conditioning hidden layers, [k+1] conditioning
// output layer (-> v), [k+2] fused layer (input vec(u v^T)), [k+3] output layer;
// k = conditioning_hidden.size().
class ConditionedModel : public DynamicsModel {
 public:
  const ConditionedModelSettings& settings() const { return settings_; }
  int conditioning_dim() const override { return settings_.conditioning_dim; }
  std::vector<std::int32_t> architecture() const override;

  std::size_t state_layer() const { return 0; }
  std::size_t conditioning_out_layer() const { return settings_.conditioning_hidden.size() + 1; }
  std::size_t fused_layer() const { return settings_.conditioning_hidden.size() + 2; }
  std::size_t output_layer() const { return settings_.conditioning_hidden.size() + 3; }

  // v for one raw conditioning vector (conditioning_dim).
  Vector conditioning_code(const ConstMatrixRef& conditioning) const;

 protected:
  ConditionedModel(ModelKind kind, const ConditionedModelSettings& settings);

  void resize_cache(ForwardCache& cache, Eigen::Index n, Eigen::Index cond_cols) const override;
  void forward_prepare(const ConstMatrixRef& conditioning, ForwardCache& cache) const override;
  void forward_cols(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                    ForwardCache& cache, Eigen::Index c0, Eigen::Index n) const override;
  void resize_scratch(BackwardScratch& scratch, Eigen::Index n) const override;
  void backward_cols(const ConstMatrixRef& x, const ConstMatrixRef& conditioning,
                     const ForwardCache& cache, const ConstMatrixRef& d_output,
                     BackwardScratch& scratch, LayerList& grads, Eigen::Index c0, Eigen::Index n,
                     bool accumulate) const override;

 private:
  void conditioning_cols(const ConstMatrixRef& conditioning, ForwardCache& cache, Eigen::Index c0,
                         Eigen::Index n) const;
  ConditionedModelSettings settings_;
};

class ImageConditionedModel final : public ConditionedModel {
 public:
  explicit ImageConditionedModel(const ImageModelSettings& settings = {});
  std::unique_ptr<DynamicsModel> clone() const override;
  static ImageConditionedModel from_bytes(const std::uint8_t* data, std::size_t size);
  static ImageConditionedModel load(const std::filesystem::path& path);
};

class OneHotConditionedModel final : public ConditionedModel {
 public:
  explicit OneHotConditionedModel(const OneHotModelSettings& settings = {});
  std::unique_ptr<DynamicsModel> clone() const override;
  static OneHotConditionedModel from_bytes(const std::uint8_t* data, std::size_t size);
  static OneHotConditionedModel load(const std::filesystem::path& path);
};

}  // namespace roachlab::learning
