#include "test_model.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include <onnx/onnx_pb.h>

namespace cooptraj::cnn_seg::test {

LinearHead LinearHead::zeros(std::string head_name, int planes) {
  LinearHead h;
  h.name = std::move(head_name);
  h.weight.assign(static_cast<std::size_t>(planes), std::array<float, 8>{});
  h.bias.assign(static_cast<std::size_t>(planes), 0.0F);
  return h;
}

namespace {

void set_shape(onnx::ValueInfoProto* v, const std::string& name, const std::vector<std::int64_t>& dims) {
  v->set_name(name);
  auto* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  for (const std::int64_t d : dims) t->mutable_shape()->add_dim()->set_dim_value(d);
}

}  // namespace

std::vector<unsigned char> onnx_bytes(const TestNet& net) {
  onnx::ModelProto model;
  model.set_ir_version(7);
  model.set_producer_name("cooptraj-test");
  auto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(11);
  auto* graph = model.mutable_graph();
  graph->set_name("cnn_seg_test");
  set_shape(graph->add_input(), net.input_name, {1, net.input_channels, net.rows, net.cols});
  for (const LinearHead& h : net.heads) {
    const auto planes = static_cast<std::int64_t>(h.weight.size());
    auto* w = graph->add_initializer();
    w->set_name(h.name + "_w");
    w->set_data_type(onnx::TensorProto::FLOAT);
    for (const std::int64_t d : {planes, static_cast<std::int64_t>(net.input_channels), std::int64_t{1}, std::int64_t{1}}) {
      w->add_dims(d);
    }
    for (const auto& row : h.weight) {
      for (int c = 0; c < net.input_channels; ++c) w->add_float_data(c < 8 ? row[static_cast<std::size_t>(c)] : 0.0F);
    }
    auto* b = graph->add_initializer();
    b->set_name(h.name + "_b");
    b->set_data_type(onnx::TensorProto::FLOAT);
    b->add_dims(planes);
    for (const float v : h.bias) b->add_float_data(v);

    auto* node = graph->add_node();
    node->set_op_type("Conv");
    node->set_name(h.name);
    node->add_input(net.input_name);
    node->add_input(h.name + "_w");
    node->add_input(h.name + "_b");
    node->add_output(h.name);
    auto* k = node->add_attribute();
    k->set_name("kernel_shape");
    k->set_type(onnx::AttributeProto::INTS);
    k->add_ints(1);
    k->add_ints(1);
    set_shape(graph->add_output(), h.name, {1, planes, net.rows, net.cols});
  }
  std::string bytes;
  if (!model.SerializeToString(&bytes)) throw std::runtime_error("onnx: SerializeToString failed");
  return {bytes.begin(), bytes.end()};
}

std::string caffe_prototxt(const TestNet& net) {
  std::ostringstream p;
  p << "name: \"cnn_seg_test\"\n"
    << "input: \"" << net.input_name << "\"\n"
    << "input_shape { dim: 1 dim: " << net.input_channels << " dim: " << net.rows << " dim: " << net.cols
    << " }\n";
  p << "layer { name: \"split\" type: \"Slice\" bottom: \"" << net.input_name << "\"\n";
  for (int c = 0; c < net.input_channels; ++c) p << "  top: \"in" << c << "\"\n";
  p << "  slice_param { axis: 1";
  for (int c = 1; c < net.input_channels; ++c) p << " slice_point: " << c;
  p << " } }\n";
  for (const LinearHead& h : net.heads) {
    std::vector<std::string> tops;
    for (std::size_t k = 0; k < h.weight.size(); ++k) {
      int plane = 0;
      float scale = 0.0F;
      int used = 0;
      for (int c = 0; c < 8; ++c) {
        if (h.weight[k][static_cast<std::size_t>(c)] != 0.0F) {
          plane = c;
          scale = h.weight[k][static_cast<std::size_t>(c)];
          ++used;
        }
      }
      if (used > 1) throw std::invalid_argument("caffe_prototxt: a head row mixes input planes");
      const std::string top = h.weight.size() == 1 ? h.name : h.name + "_" + std::to_string(k);
      p << "layer { name: \"" << top << "\" type: \"Power\" bottom: \"in" << plane << "\" top: \"" << top
        << "\" power_param { power: 1 scale: " << scale << " shift: " << h.bias[k] << " } }\n";
      tops.push_back(top);
    }
    if (tops.size() > 1) {
      p << "layer { name: \"" << h.name << "\" type: \"Concat\"";
      for (const std::string& t : tops) p << " bottom: \"" << t << "\"";
      p << " top: \"" << h.name << "\" concat_param { axis: 1 } }\n";
    }
  }
  return p.str();
}

namespace {

// Protocol-buffer wire format, just what a caffemodel needs.
class Pb {
 public:
  void varint(std::uint64_t v) {
    while (v >= 0x80U) {
      bytes.push_back(static_cast<unsigned char>(v | 0x80U));
      v >>= 7U;
    }
    bytes.push_back(static_cast<unsigned char>(v));
  }
  void key(std::uint32_t field, std::uint32_t wire_type) { varint((static_cast<std::uint64_t>(field) << 3U) | wire_type); }
  void bytes_field(std::uint32_t field, const std::vector<unsigned char>& b) {
    key(field, 2);
    varint(b.size());
    bytes.insert(bytes.end(), b.begin(), b.end());
  }
  void string_field(std::uint32_t field, const std::string& s) { bytes_field(field, {s.begin(), s.end()}); }
  void packed_floats(std::uint32_t field, const std::vector<float>& v) {
    std::vector<unsigned char> raw(v.size() * 4);
    for (std::size_t i = 0; i < v.size(); ++i) {
      std::uint32_t u = 0;
      std::memcpy(&u, &v[i], 4);
      for (int b = 0; b < 4; ++b) raw[i * 4 + static_cast<std::size_t>(b)] = static_cast<unsigned char>(u >> (8 * b));
    }
    bytes_field(field, raw);
  }
  void packed_varints(std::uint32_t field, const std::vector<std::int64_t>& v) {
    Pb inner;
    for (const std::int64_t x : v) inner.varint(static_cast<std::uint64_t>(x));
    bytes_field(field, inner.bytes);
  }
  std::vector<unsigned char> bytes;
};

// caffe.proto: BlobProto { data = 5 (packed float); shape = 7 (BlobShape { dim = 1 (packed int64) }) }.
std::vector<unsigned char> blob(const std::vector<std::int64_t>& shape, const std::vector<float>& data) {
  Pb s;
  s.packed_varints(1, shape);
  Pb b;
  b.packed_floats(5, data);
  b.bytes_field(7, s.bytes);
  return b.bytes;
}

}  // namespace

CaffeFiles caffe_conv_files(const TestNet& net) {
  CaffeFiles files;
  std::ostringstream p;
  p << "name: \"cnn_seg_test\"\n"
    << "input: \"" << net.input_name << "\"\n"
    << "input_shape { dim: 1 dim: " << net.input_channels << " dim: " << net.rows << " dim: " << net.cols
    << " }\n";
  Pb model;  // NetParameter { name = 1; layer = 100 (LayerParameter) }
  model.string_field(1, "cnn_seg_test");
  for (const LinearHead& h : net.heads) {
    p << "layer { name: \"" << h.name << "\" type: \"Convolution\" bottom: \"" << net.input_name
      << "\" top: \"" << h.name << "\" convolution_param { num_output: " << h.weight.size()
      << " kernel_size: 1 } }\n";
    std::vector<float> w;
    for (const auto& row : h.weight) {
      for (int c = 0; c < net.input_channels; ++c) w.push_back(c < 8 ? row[static_cast<std::size_t>(c)] : 0.0F);
    }
    const auto planes = static_cast<std::int64_t>(h.weight.size());
    Pb layer;  // LayerParameter { name = 1; type = 2; bottom = 3; top = 4; blobs = 7 }
    layer.string_field(1, h.name);
    layer.string_field(2, "Convolution");
    layer.string_field(3, net.input_name);
    layer.string_field(4, h.name);
    layer.bytes_field(7, blob({planes, net.input_channels, 1, 1}, w));
    layer.bytes_field(7, blob({planes}, h.bias));
    model.bytes_field(100, layer.bytes);
  }
  files.prototxt = p.str();
  files.caffemodel = model.bytes;
  return files;
}

void write_file(const std::filesystem::path& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

TempDir::TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = std::string("cooptraj_cnn_seg_") + (info != nullptr ? info->test_suite_name() : "x") +
                           "_" + (info != nullptr ? info->name() : "y") + "_" + std::to_string(::getpid());
  path_ = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace cooptraj::cnn_seg::test
