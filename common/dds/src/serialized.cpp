#include "roachlab/dds/serialized.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>

namespace roachlab::dds {
namespace {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

// Host-clock fields per type: one list drives both the shift and host_time_fields().
template <class T>
struct HostTimes;

#define ROACHLAB_TIMES(Type, ...)                                           \
  template <>                                                               \
  struct HostTimes<roach::Type> {                                           \
    static constexpr const char* kName = #Type;                             \
    template <class F>                                                      \
    static void each(roach::Type& m, F&& f) {                               \
      ROACHLAB_TIMES_APPLY(m, f, __VA_ARGS__)                               \
    }                                                                       \
    static std::vector<std::string> names() { return split(#__VA_ARGS__); } \
  };

std::vector<std::string> split(std::string_view list) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : list) {
    if (c == ',') {
      if (!cur.empty())
        out.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  if (!cur.empty())
    out.push_back(cur);
  return out;
}

// Up to four fields per type (the most any roachlab type has is three).
#define ROACHLAB_TIMES_APPLY(m, f, ...)                                                \
  ROACHLAB_TIMES_PICK(__VA_ARGS__, ROACHLAB_T4, ROACHLAB_T3, ROACHLAB_T2, ROACHLAB_T1, \
                      ROACHLAB_T0)                                                     \
  (m, f, __VA_ARGS__)
#define ROACHLAB_TIMES_PICK(_1, _2, _3, _4, NAME, ...) NAME
#define ROACHLAB_T0(m, f, ...)
#define ROACHLAB_T1(m, f, a) f(m.a());
#define ROACHLAB_T2(m, f, a, b) \
  f(m.a());                     \
  f(m.b());
#define ROACHLAB_T3(m, f, a, b, c) \
  f(m.a());                        \
  f(m.b());                        \
  f(m.c());
#define ROACHLAB_T4(m, f, a, b, c, d) \
  f(m.a());                           \
  f(m.b());                           \
  f(m.c());                           \
  f(m.d());

ROACHLAB_TIMES(MotorCommand, issue_time_ns, expiry_time_ns, input_time_ns)
ROACHLAB_TIMES(RobotTelemetry, command_send_time_ns, gateway_receive_time_ns)
ROACHLAB_TIMES(RigidBodyPose, camera_mid_exposure_time_ns, receive_time_ns)
ROACHLAB_TIMES(CameraImage, capture_time_ns)
ROACHLAB_TIMES(TerrainFeatures, capture_time_ns, publish_time_ns)
ROACHLAB_TIMES(PlannerStatus, stamp_ns)
ROACHLAB_TIMES(ServiceStatus, stamp_ns)
ROACHLAB_TIMES(SimGroundTruth, stamp_ns)
ROACHLAB_TIMES(PlannerPath, stamp_ns)

// Types without host-clock fields.
template <>
struct HostTimes<roach::PathSpec> {
  static constexpr const char* kName = "PathSpec";
  template <class F>
  static void each(roach::PathSpec&, F&&) {}
  static std::vector<std::string> names() { return {}; }
};
template <>
struct HostTimes<roach::SimControl> {
  static constexpr const char* kName = "SimControl";
  template <class F>
  static void each(roach::SimControl&, F&&) {}
  static std::vector<std::string> names() { return {}; }
};

template <class T>
class TypedSerializedReader final : public SerializedReader {
 public:
  TypedSerializedReader(Participant& p, const Topic<T>& topic, SerializedCallback cb)
      : callback_(std::move(cb)),
        reader_(p.create_reader(
            topic, [this](const T& sample, const SampleMeta& meta) { on_sample(sample, meta); })) {}
  std::int32_t matched() const override { return reader_->matched(); }

 private:
  // Runs on the reader's listener thread only: payload_ is reused across samples.
  void on_sample(const T& sample, const SampleMeta& meta) {
    T& s = const_cast<T&>(sample);
    const std::uint32_t size = type_.getSerializedSizeProvider(&s)();
    if (payload_.max_size < size)
      payload_.reserve(size);
    // Zeroed first: CDR's alignment padding is otherwise whatever the buffer held before, and
    // the same sample would not always give the same bytes.
    std::fill(payload_.data, payload_.data + size, std::uint8_t{0});
    payload_.length = 0;
    payload_.pos = 0;
    if (!type_.serialize(&s, &payload_))
      return;
    callback_(payload_.data, payload_.length, meta);
  }

  typename PubSubTypeOf<T>::type type_;
  Payload payload_;
  SerializedCallback callback_;
  std::unique_ptr<Reader<T>> reader_;
};

template <class T>
class TypedSerializedWriter final : public SerializedWriter {
 public:
  TypedSerializedWriter(Participant& p, const Topic<T>& topic) : writer_(p.create_writer(topic)) {}
  bool write(const std::uint8_t* data, std::size_t size, std::int64_t shift_ns) override {
    if (size > payload_.max_size)
      payload_.reserve(static_cast<std::uint32_t>(size));
    std::copy(data, data + size, payload_.data);
    payload_.length = static_cast<std::uint32_t>(size);
    payload_.pos = 0;
    bool ok = false;
    try {
      ok = type_.deserialize(&payload_, &sample_);
    } catch (const std::exception&) {
      ok = false;  // fastcdr throws on a buffer that ends early
    }
    if (!ok)
      return false;
    if (shift_ns != 0)
      HostTimes<T>::each(sample_, [shift_ns](std::int64_t& t) {
        if (t != 0)  // 0 means "not set" in every roachlab time field
          t += shift_ns;
      });
    return writer_->write(sample_);
  }
  std::int32_t matched() const override { return writer_->matched(); }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) override {
    return writer_->wait_for_acknowledgments(timeout);
  }

 private:
  typename PubSubTypeOf<T>::type type_;
  Payload payload_;
  T sample_{};
  std::unique_ptr<Writer<T>> writer_;
};

}  // namespace

std::unique_ptr<SerializedReader> create_serialized_reader(Participant& participant,
                                                           std::string_view topic,
                                                           SerializedCallback callback) {
#define ROACHLAB_SER_READER(constant, Type, name, role)                                        \
  if (topic == name)                                                                           \
    return std::make_unique<TypedSerializedReader<roach::Type>>(participant, topics::constant, \
                                                                std::move(callback));
  ROACHLAB_DDS_TOPICS(ROACHLAB_SER_READER)
#undef ROACHLAB_SER_READER
  throw DdsError("no roachlab topic is called '" + std::string(topic) + "'");
}

std::unique_ptr<SerializedWriter> create_serialized_writer(Participant& participant,
                                                           std::string_view topic) {
#define ROACHLAB_SER_WRITER(constant, Type, name, role) \
  if (topic == name)                                    \
    return std::make_unique<TypedSerializedWriter<roach::Type>>(participant, topics::constant);
  ROACHLAB_DDS_TOPICS(ROACHLAB_SER_WRITER)
#undef ROACHLAB_SER_WRITER
  throw DdsError("no roachlab topic is called '" + std::string(topic) + "'");
}

std::vector<std::string> host_time_fields() {
  std::vector<std::string> out;
#define ROACHLAB_SER_FIELDS(constant, Type, name, role) \
  for (const auto& f : HostTimes<roach::Type>::names()) \
    out.push_back(std::string(HostTimes<roach::Type>::kName) + "." + f);
  ROACHLAB_DDS_TOPICS(ROACHLAB_SER_FIELDS)
#undef ROACHLAB_SER_FIELDS
  return out;
}

}  // namespace roachlab::dds
