// The one place of cnn_seg that touches files: it turns the paths of a
// ModelConfig into ModelBytes. Everything downstream works on memory.
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cooptraj/cnn_seg/cnn_model.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::cnn_seg {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::vector<unsigned char> read_file(const std::string& path, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw IoError(std::string("cnn_seg: cannot read ") + what + " '" + path + "': " +
                  (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw IoError(std::string("cnn_seg: cannot open ") + what + " '" + path + "': " + std::strerror(errno));
  }
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw IoError(std::string("cnn_seg: read error in ") + what + " '" + path + "'");
  }
  if (bytes.empty()) {
    throw IoError(std::string("cnn_seg: ") + what + " '" + path + "' is empty");
  }
  return bytes;
}

}  // namespace

ModelBytes load_model_files(const ModelConfig& config) {
  if (config.model_path.empty()) {
    throw ConfigError("cnn_seg: model_path is empty (CoopTraj ships no weights: give an .onnx or Caffe model)");
  }
  const std::string model_ext = lower_extension(config.model_path);
  const std::string config_ext = lower_extension(config.config_path);
  ModelBytes bytes;
  bytes.source = config.model_path;
  if (model_ext == ".onnx") {
    if (!config.config_path.empty()) {
      throw ConfigError("cnn_seg: config_path '" + config.config_path + "' is for Caffe models only, model '" +
                        config.model_path + "' is ONNX");
    }
    bytes.format = ModelFormat::kOnnx;
    bytes.model = read_file(config.model_path, "ONNX model");
    return bytes;
  }
  if (model_ext == ".caffemodel") {
    if (config_ext != ".prototxt") {
      throw ConfigError("cnn_seg: Caffe weights '" + config.model_path +
                        "' need config_path set to their .prototxt, got '" + config.config_path + "'");
    }
    bytes.format = ModelFormat::kCaffe;
    bytes.model = read_file(config.model_path, "Caffe weights");
    bytes.config = read_file(config.config_path, "Caffe prototxt");
    return bytes;
  }
  if (model_ext == ".prototxt") {
    // A prototxt alone is a weightless net (layers without parameters).
    if (!config.config_path.empty() && config_ext != ".caffemodel") {
      throw ConfigError("cnn_seg: config_path '" + config.config_path + "' beside prototxt '" +
                        config.model_path + "' must be a .caffemodel");
    }
    bytes.format = ModelFormat::kCaffe;
    bytes.config = read_file(config.model_path, "Caffe prototxt");
    if (!config.config_path.empty()) {
      bytes.model = read_file(config.config_path, "Caffe weights");
      bytes.source = config.config_path + " + " + config.model_path;
    }
    return bytes;
  }
  throw ConfigError("cnn_seg: model '" + config.model_path +
                    "' has an unknown extension (expected .onnx, .caffemodel or .prototxt)");
}

}  // namespace cooptraj::cnn_seg
