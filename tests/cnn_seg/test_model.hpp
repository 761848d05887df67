#pragma once
// Builds small ONNX and Caffe models whose outputs are known linear maps of
// the feature channels (1x1 convolutions), so the whole path can be checked
// without trained weights.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "cooptraj/cnn_seg/cnn_model.hpp"

namespace cooptraj::cnn_seg::test {

/// One output of the test network: out[k] = bias[k] + sum_c weight[k][c] * in[c]
/// (a 1x1 convolution over the 8 input planes).
struct LinearHead {
  std::string name;
  std::vector<std::array<float, 8>> weight;  ///< one row per output plane
  std::vector<float> bias;                   ///< one per output plane
  /// Planes of the head, all zero.
  static LinearHead zeros(std::string head_name, int planes);
};

/// A model with input `input_name` [1, input_channels, rows, cols] and one
/// Conv node per head (node name = output name = head name).
struct TestNet {
  std::string input_name = "data";
  int input_channels = 8;
  int rows = 0;
  int cols = 0;
  std::vector<LinearHead> heads;
};

/// The ONNX bytes of `net` (opset 11, written with onnx::ModelProto).
std::vector<unsigned char> onnx_bytes(const TestNet& net);

/// The same network as a weightless Caffe prototxt (Slice + Power + Concat),
/// for heads whose rows each use at most one input plane.
std::string caffe_prototxt(const TestNet& net);

/// The same network as a Caffe deploy prototxt of 1x1 Convolution layers plus
/// its .caffemodel (NetParameter protobuf bytes, encoded here by hand because
/// Debian ships no caffe.proto classes).
struct CaffeFiles {
  std::string prototxt;
  std::vector<unsigned char> caffemodel;
};
CaffeFiles caffe_conv_files(const TestNet& net);

/// Writes bytes to `path`.
void write_file(const std::filesystem::path& path, const std::vector<unsigned char>& bytes);
/// A fresh directory under the system temp dir, named after the running test
/// and the process id; removed again when the object goes out of scope.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  /// `name` inside the directory.
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace cooptraj::cnn_seg::test
