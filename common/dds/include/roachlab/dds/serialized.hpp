// Topics by name, as the CDR bytes of their samples (the 4-byte encapsulation header included,
// as on the wire): what `roachlab bag` records and plays, and what a bridge forwards, without the
// caller naming a type. The endpoints are the typed ones of participant.hpp with the topic's own
// QoS role; bytes are made and read by the fastddsgen type support of idl/roach.idl.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "roachlab/dds/participant.hpp"

namespace roachlab::dds {

class SerializedReader {
 public:
  virtual ~SerializedReader() = default;
  virtual std::int32_t matched() const = 0;
};

class SerializedWriter {
 public:
  virtual ~SerializedWriter() = default;
  // Decodes `size` bytes as the topic's type, moves every host-clock time field (the IDL's
  // "[ns, host clock]" fields) by `shift_ns`, and writes the sample. False when the bytes do not
  // decode as that type (nothing is written) or DDS refused the sample.
  virtual bool write(const std::uint8_t* data, std::size_t size, std::int64_t shift_ns = 0) = 0;
  virtual std::int32_t matched() const = 0;
  // Reliable topics: waits until every matched reader acknowledged what was written (false at
  // the timeout). Call it before destroying the writer so the last samples are not lost.
  virtual bool wait_for_acknowledgments(std::chrono::milliseconds timeout) = 0;
};

// Called on a DDS thread with each sample's bytes (valid during the call only).
using SerializedCallback =
    std::function<void(const std::uint8_t* data, std::size_t size, const SampleMeta& meta)>;

// DdsError for a name that is not in kAllTopics.
std::unique_ptr<SerializedReader> create_serialized_reader(Participant& participant,
                                                           std::string_view topic,
                                                           SerializedCallback callback);
std::unique_ptr<SerializedWriter> create_serialized_writer(Participant& participant,
                                                           std::string_view topic);

// Every host-clock time field the writers shift, as "Type.field" (e.g.
// "MotorCommand.expiry_time_ns"); a test checks it against the IDL's comments.
std::vector<std::string> host_time_fields();

}  // namespace roachlab::dds
