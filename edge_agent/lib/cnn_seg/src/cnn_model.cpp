#include "cooptraj/cnn_seg/cnn_model.hpp"

#include <algorithm>
#include <sstream>
#include <string>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "cooptraj/common/error.hpp"

namespace cooptraj::cnn_seg {

namespace {

// One requested output: layer name, expected plane count, destination.
struct OutputSpec {
  std::string name;
  int planes;
};

std::string shape_string(const cv::Mat& m) {
  std::ostringstream s;
  s << '[';
  for (int d = 0; d < m.dims; ++d) s << (d > 0 ? ", " : "") << m.size[d];
  s << ']';
  return s.str();
}

std::string expected_string(int planes, int rows, int cols) {
  return "[1, " + std::to_string(planes) + ", " + std::to_string(rows) + ", " + std::to_string(cols) + "]";
}

bool has_shape(const cv::Mat& m, int planes, int rows, int cols) {
  return m.dims == 4 && m.type() == CV_32F && m.size[0] == 1 && m.size[1] == planes && m.size[2] == rows &&
         m.size[3] == cols;
}

}  // namespace

void CnnOutputs::resize(int grid_rows, int grid_cols, int classes) {
  rows = grid_rows;
  cols = grid_cols;
  num_classes = classes;
  const std::size_t cells = static_cast<std::size_t>(grid_rows) * static_cast<std::size_t>(grid_cols);
  offset_m.assign(2 * cells, 0.0F);
  objectness.assign(cells, 0.0F);
  confidence.assign(cells, 0.0F);
  height_m.assign(cells, 0.0F);
  class_prob.assign(static_cast<std::size_t>(std::max(classes, 0)) * cells, 0.0F);
}

struct CnnModel::Impl {
  cv::dnn::Net net;
  std::vector<OutputSpec> outputs;  // offset, objectness, confidence, height, class
  std::vector<cv::String> names;
  std::vector<cv::Mat> results;
  std::string source;

  // Runs the net on `input` and checks every output's shape; the error text or "".
  std::string forward(const float* input, int rows, int cols, const std::string& input_name) {
    const int sizes[4] = {1, kFeatureChannels, rows, cols};
    // OpenCV copies the input blob in setInput(); it never writes through this pointer.
    const cv::Mat blob(4, sizes, CV_32F, const_cast<float*>(input));  // NOLINT(cppcoreguidelines-pro-type-const-cast)
    try {
      net.setInput(blob, input_name);
      net.forward(results, names);
    } catch (const cv::Exception& e) {
      return std::string("OpenCV DNN: ") + e.what();
    }
    if (results.size() != outputs.size()) {
      return "the network returned " + std::to_string(results.size()) + " outputs, expected " +
             std::to_string(outputs.size());
    }
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      if (!has_shape(results[i], outputs[i].planes, rows, cols)) {
        return "output '" + outputs[i].name + "' has shape " + shape_string(results[i]) +
               (results[i].type() == CV_32F ? "" : " (not float32)") + ", expected " +
               expected_string(outputs[i].planes, rows, cols);
      }
    }
    return {};
  }
};

CnnModel::CnnModel(const ModelBytes& bytes, const ModelConfig& config, int rows, int cols)
    : impl_(std::make_unique<Impl>()), config_(config), rows_(rows), cols_(cols) {
  const std::string& src = bytes.source.empty() ? std::string("<memory>") : bytes.source;
  impl_->source = src;
  if (rows < 1 || cols < 1) {
    throw ConfigError("cnn_seg: model '" + src + "': grid must be at least 1 x 1");
  }
  if (config.num_classes < 1) {
    throw ConfigError("cnn_seg: model '" + src + "': num_classes must be >= 1, got " +
                      std::to_string(config.num_classes));
  }
  try {
    if (bytes.format == ModelFormat::kOnnx) {
      if (bytes.model.empty()) throw ConfigError("cnn_seg: model '" + src + "' is empty");
      impl_->net = cv::dnn::readNetFromONNX(reinterpret_cast<const char*>(bytes.model.data()), bytes.model.size());
    } else {
      if (bytes.config.empty()) throw ConfigError("cnn_seg: Caffe model '" + src + "' has no prototxt");
      impl_->net = cv::dnn::readNetFromCaffe(reinterpret_cast<const char*>(bytes.config.data()),
                                             bytes.config.size(),
                                             bytes.model.empty() ? nullptr
                                                                 : reinterpret_cast<const char*>(bytes.model.data()),
                                             bytes.model.size());
    }
  } catch (const cv::Exception& e) {
    throw ConfigError("cnn_seg: cannot parse model '" + src + "': " + e.what());
  }
  if (impl_->net.empty()) {
    throw ConfigError("cnn_seg: model '" + src + "' holds no network");
  }
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);

  impl_->outputs = {{config.offset_output, 2},
                    {config.objectness_output, 1},
                    {config.confidence_output, 1},
                    {config.height_output, 1},
                    {config.class_output, config.num_classes}};
  for (const OutputSpec& o : impl_->outputs) {
    if (impl_->net.getLayerId(o.name) < 0) {
      throw ConfigError("cnn_seg: model '" + src + "' has no output '" + o.name + "'");
    }
    impl_->names.emplace_back(o.name);
  }

  // Dry run: proves the input name, the input shape and every output shape now,
  // instead of failing on the first frame.
  const std::vector<float> zeros(static_cast<std::size_t>(kFeatureChannels) * static_cast<std::size_t>(rows) *
                                     static_cast<std::size_t>(cols),
                                 0.0F);
  const std::string error = impl_->forward(zeros.data(), rows, cols, config.input_name);
  if (!error.empty()) {
    throw ConfigError("cnn_seg: model '" + src + "' does not fit input '" + config.input_name + "' " +
                      expected_string(kFeatureChannels, rows, cols) + ": " + error);
  }
}

CnnModel::~CnnModel() = default;
CnnModel::CnnModel(CnnModel&&) noexcept = default;
CnnModel& CnnModel::operator=(CnnModel&&) noexcept = default;

Status CnnModel::infer(const FeatureMap& features, CnnOutputs& out) {
  const std::size_t cells = static_cast<std::size_t>(rows_) * static_cast<std::size_t>(cols_);
  if (features.rows != rows_ || features.cols != cols_ || features.data.size() != cells * kFeatureChannels) {
    return {StatusCode::kInvalidArgument, "feature map is " + std::to_string(features.rows) + " x " +
                                              std::to_string(features.cols) + ", model grid is " +
                                              std::to_string(rows_) + " x " + std::to_string(cols_)};
  }
  const std::string error = impl_->forward(features.data.data(), rows_, cols_, config_.input_name);
  if (!error.empty()) {
    return {StatusCode::kInternal, "model '" + impl_->source + "': " + error};
  }
  out.resize(rows_, cols_, config_.num_classes);
  std::vector<float>* planes[5] = {&out.offset_m, &out.objectness, &out.confidence, &out.height_m, &out.class_prob};
  for (std::size_t i = 0; i < 5; ++i) {
    // forward() hands back fresh continuous blobs; clone() only guards the exception.
    const cv::Mat m = impl_->results[i].isContinuous() ? impl_->results[i] : impl_->results[i].clone();
    std::copy_n(m.ptr<float>(), planes[i]->size(), planes[i]->begin());
  }
  return Status::ok();
}

}  // namespace cooptraj::cnn_seg
