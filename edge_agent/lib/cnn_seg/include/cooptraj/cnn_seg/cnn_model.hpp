#pragma once
/// @file cnn_model.hpp
/// The network stage of Apollo's CNN segmentation, run with OpenCV DNN on the
/// CPU. CoopTraj ships no weights: the user brings an ONNX file or a Caffe
/// prototxt (+ caffemodel), e.g. Apollo's cnn_seg model or one trained alike.
///
/// Expected layout (N = 1, rows x cols = the feature grid, NCHW float32):
///   input  `input_name`        [1, 8, rows, cols]  the FeatureMap (plane order = ChannelOrder)
///   output `offset_output`     [1, 2, rows, cols]  centre offset [m]: plane 0 along +row
///                                                  (towards -x), plane 1 along +col (towards -y);
///                                                  the cell's object centre is at
///                                                  (row + off0 / row_size_m, col + off1 / col_size_m)
///   output `objectness_output` [1, 1, rows, cols]  P(cell belongs to an object), in [0, 1]
///   output `confidence_output` [1, 1, rows, cols]  positiveness / detection confidence, in [0, 1]
///   output `height_output`     [1, 1, rows, cols]  object top height [m] (sensor frame z)
///   output `class_output`      [1, K, rows, cols]  class probabilities, K = class count
/// Outputs are read as they are: probabilities must already be after the
/// sigmoid / softmax (as in Apollo's deploy prototxt). Apollo's names are the
/// defaults: data, instance_pt, category_score, confidence_score, height_pt,
/// class_score.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cooptraj/cnn_seg/feature_map.hpp"
#include "cooptraj/common/status.hpp"

namespace cooptraj::cnn_seg {

/// Which importer reads the model.
enum class ModelFormat : std::uint8_t {
  kOnnx = 0,   ///< one .onnx file
  kCaffe = 1,  ///< .prototxt (+ optional .caffemodel weights)
};

/// Where the model comes from and how its blobs are named.
struct ModelConfig {
  /// .onnx file, or the Caffe .caffemodel (weights) / .prototxt (when it has no weights file).
  std::string model_path;
  /// Caffe only: the .prototxt that goes with a .caffemodel; empty for ONNX.
  std::string config_path;
  std::string input_name = "data";                     ///< input blob name
  std::string offset_output = "instance_pt";           ///< centre offset, 2 planes [m]
  std::string objectness_output = "category_score";    ///< objectness, 1 plane
  std::string confidence_output = "confidence_score";  ///< positiveness, 1 plane
  std::string height_output = "height_pt";             ///< object height, 1 plane [m]
  std::string class_output = "class_score";            ///< class probabilities, `num_classes` planes
  int num_classes = 5;                                 ///< K; Apollo: unknown, small motor, big motor, non-motor, pedestrian
};

/// A model held in memory: what load_model_files() returns, or bytes a test builds.
struct ModelBytes {
  ModelFormat format = ModelFormat::kOnnx;
  std::vector<unsigned char> model;   ///< ONNX bytes, or Caffe weights (may be empty: no weights)
  std::vector<unsigned char> config;  ///< Caffe prototxt text; empty for ONNX
  std::string source;                 ///< name used in error messages, e.g. the file path
};

/// Reads the files of `config` (format from the extensions: .onnx, .caffemodel,
/// .prototxt). Throws IoError naming the file when one cannot be read or is
/// empty, ConfigError for an unknown extension or a missing Caffe prototxt.
/// (The one file-reading seam of this library.)
ModelBytes load_model_files(const ModelConfig& config);

/// The network outputs of one frame, each plane rows * cols floats (row-major).
struct CnnOutputs {
  int rows = 0;         ///< grid rows
  int cols = 0;         ///< grid columns
  int num_classes = 0;  ///< class planes in `class_prob`
  std::vector<float> offset_m;    ///< 2 planes: row offset, col offset [m]
  std::vector<float> objectness;  ///< 1 plane, [0, 1]
  std::vector<float> confidence;  ///< 1 plane, [0, 1]
  std::vector<float> height_m;    ///< 1 plane [m]
  std::vector<float> class_prob;  ///< num_classes planes

  /// Sizes every plane for a rows x cols grid with `classes` classes, all zero.
  void resize(int grid_rows, int grid_cols, int classes);
};

/// An OpenCV DNN network on the CPU backend, checked at construction. Not
/// thread-safe: one instance per thread. Output names are looked up as OpenCV
/// layer names (ONNX: the node's first output name; Caffe: the layer name).
class CnnModel {
 public:
  /// Parses `bytes` and runs one forward pass on an all-zero input to check
  /// every output's shape. Throws ConfigError naming `bytes.source` when the
  /// model cannot be parsed, rejects a [1, 8, rows, cols] input, lacks an
  /// output, or an output has the wrong shape.
  CnnModel(const ModelBytes& bytes, const ModelConfig& config, int rows, int cols);
  ~CnnModel();
  /// Movable, not copyable (it owns the network).
  CnnModel(CnnModel&&) noexcept;
  /// Movable, not copyable (it owns the network).
  CnnModel& operator=(CnnModel&&) noexcept;
  CnnModel(const CnnModel&) = delete;
  CnnModel& operator=(const CnnModel&) = delete;

  /// Runs the network on `features` (must match the grid given at construction)
  /// and fills `out`. A failure returns a status (kInvalidArgument for a
  /// wrong-size map, kInternal for an OpenCV error); never throws.
  Status infer(const FeatureMap& features, CnnOutputs& out);

  /// Grid rows the model was checked for.
  [[nodiscard]] int rows() const noexcept { return rows_; }
  /// Grid columns the model was checked for.
  [[nodiscard]] int cols() const noexcept { return cols_; }
  /// Blob names and class count.
  [[nodiscard]] const ModelConfig& config() const noexcept { return config_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ModelConfig config_;
  int rows_;
  int cols_;
};

}  // namespace cooptraj::cnn_seg
