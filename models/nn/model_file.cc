#include "models/nn/model_file.h"

#include "absl/strings/str_cat.h"
#include "models/nn/binary_io.h"

namespace radsearch::nn {
namespace {

constexpr char kMagic[4] = {'R', 'S', 'Q', 'N'};
constexpr std::uint32_t kMaxLayers = 64;

}  // namespace

void WriteModelHeader(const NetworkSpec& spec, ByteWriter* out) {
  ByteWriter& w = *out;
  w.Raw(kMagic, 4);
  const bool window = spec.view != InputView::kWholeArea;
  w.U32(window ? kModelFormatVersion : 1);
  w.U32(spec.input_channels);
  w.U32(spec.input_height);
  w.U32(spec.input_width);
  w.U32(spec.convs.size());
  for (const ConvSpec& c : spec.convs) {
    w.U32(c.filters);
    w.U32(static_cast<std::uint32_t>(c.activation));
    w.U32(c.pool ? 1 : 0);
  }
  w.U32(spec.dense.size());
  for (const DenseSpec& d : spec.dense) {
    w.U32(d.units);
    w.U32(static_cast<std::uint32_t>(d.activation));
  }
  w.U32(spec.num_actions);
  if (window) {
    w.U32(static_cast<std::uint32_t>(spec.view));
    w.U32(spec.window_cell);
    w.U32(spec.move_features);
  }
}

std::string SerializeModel(const QNetwork& net) {
  ByteWriter w;
  WriteModelHeader(net.spec(), &w);
  w.Floats(net.params());
  w.U64(Checksum64(w.data()));
  return w.data();
}

absl::StatusOr<QNetwork> ParseModel(std::string_view bytes, const std::string& name) {
  auto bad = [&name](const std::string& why) {
    return absl::DataLossError(absl::StrCat("model file ", name, ": ", why));
  };
  if (bytes.size() < 12) return bad("truncated (too short to be a model file)");
  if (bytes.substr(0, 4) != std::string_view(kMagic, 4))
    return bad("not a radsearch model (bad magic)");
  ByteReader r(bytes.substr(4));
  std::uint32_t version = 0;
  r.U32(&version);
  if (version < 1 || version > kModelFormatVersion) {
    return bad(absl::StrCat("format version ", version, " is not supported (this build reads ",
                            kModelFormatVersion, ")"));
  }
  NetworkSpec spec;
  std::uint32_t c = 0, h = 0, wd = 0, n = 0;
  if (!r.U32(&c) || !r.U32(&h) || !r.U32(&wd) || !r.U32(&n) || n > kMaxLayers) {
    return bad("truncated or corrupt architecture");
  }
  spec.input_channels = static_cast<int>(c);
  spec.input_height = static_cast<int>(h);
  spec.input_width = static_cast<int>(wd);
  spec.convs.assign(n, {});
  for (ConvSpec& cs : spec.convs) {
    std::uint32_t f = 0, a = 0, p = 0;
    if (!r.U32(&f) || !r.U32(&a) || !r.U32(&p)) return bad("truncated architecture");
    cs = {static_cast<int>(f), static_cast<Activation>(a), p != 0};
  }
  if (!r.U32(&n) || n > kMaxLayers) return bad("truncated or corrupt architecture");
  spec.dense.assign(n, {});
  for (DenseSpec& ds : spec.dense) {
    std::uint32_t u = 0, a = 0;
    if (!r.U32(&u) || !r.U32(&a)) return bad("truncated architecture");
    ds = {static_cast<int>(u), static_cast<Activation>(a)};
  }
  std::uint32_t actions = 0;
  if (!r.U32(&actions)) return bad("truncated architecture");
  spec.num_actions = static_cast<int>(actions);
  if (version >= 2) {
    std::uint32_t view = 0, cell = 0, features = 0;
    if (!r.U32(&view) || !r.U32(&cell) || !r.U32(&features)) return bad("truncated architecture");
    if (view > static_cast<std::uint32_t>(InputView::kDetectorWindow) || cell > 16 ||
        features > 16) {
      return bad("bad architecture: unknown input view");
    }
    spec.view = static_cast<InputView>(view);
    spec.window_cell = static_cast<int>(cell);
    spec.move_features = static_cast<int>(features);
  }
  // Everything is checked against the spec and the file's length before the network is
  // built, so that a header cannot make this allocate what the file does not hold.
  if (absl::Status s = spec.Validate(); !s.ok()) {
    return bad(absl::StrCat("bad architecture: ", s.message()));
  }
  std::uint64_t count = 0;
  ByteReader peek = r;
  if (!peek.U64(&count)) return bad("truncated before the parameters");
  const auto needed = static_cast<std::uint64_t>(spec.ParamCount());
  if (count != needed) {
    return bad(absl::StrCat("holds ", count, " parameters, its architecture needs ", needed));
  }
  const std::uint64_t want = needed * sizeof(float) + sizeof(std::uint64_t);  // + checksum
  if (peek.remaining() < want) {
    return bad(absl::StrCat("truncated in the parameters (", bytes.size(), " bytes)"));
  }
  if (peek.remaining() > want) {
    return bad(absl::StrCat(peek.remaining() - want, " unexpected bytes after the checksum"));
  }
  absl::StatusOr<QNetwork> net = QNetwork::Create(spec);
  if (!net.ok()) return bad(absl::StrCat("bad architecture: ", net.status().message()));
  if (!r.Floats(&net->params(), count)) {
    return bad(absl::StrCat("truncated in the parameters (", bytes.size(), " bytes)"));
  }
  const size_t body = 4 + r.position();
  std::uint64_t checksum = 0;
  if (!r.U64(&checksum)) return bad("truncated before the checksum");
  if (r.remaining() != 0)
    return bad(absl::StrCat(r.remaining(), " unexpected bytes after the checksum"));
  if (checksum != Checksum64(bytes.substr(0, body)))
    return bad("checksum mismatch (the file is corrupt)");
  return net;
}

absl::Status SaveModel(const QNetwork& net, const std::string& path) {
  return WriteFileAtomic(path, SerializeModel(net));
}

absl::StatusOr<QNetwork> LoadModel(const std::string& path) {
  absl::StatusOr<std::string> bytes = ReadFile(path);
  if (!bytes.ok()) return bytes.status();
  return ParseModel(*bytes, path);
}

}  // namespace radsearch::nn
