// shoal's wire samples (common/transport/wire.h) as the Protobuf messages of
// idl/proto/shoal/samples.proto, for what is stored: a recording keeps each
// sample this way, so that it can be read without shoal (the recording's
// header carries the schema) and by later shoal versions.
//
// The conversion walks the same field lists the DDS backends expand, field
// by field, in order; CheckSchema() holds those lists against the messages
// (name, position, type). Every double keeps its bits: a sample read back
// equals the one written.
#pragma once

#include <google/protobuf/descriptor.h>

#include <string>
#include <string_view>
#include <vector>

#include "common/transport/wire.h"

namespace shoal::record {

// The message a topic type is stored as ("shoal.samples.SensorReading").
const google::protobuf::Descriptor* DescriptorOf(msg::TypeId id);
// The topic type stored as `full_name`; throws std::invalid_argument naming it.
msg::TypeId TypeNamed(std::string_view full_name);
// "SensorReading"
const char* TypeName(msg::TypeId id);

// Every disagreement between a field list and its message, one line each
// ("SensorReading field 3: wire says stamp_ns (int64), samples.proto has ...");
// empty when they agree.
std::vector<std::string> CheckSchema();

// Serialized samples.proto bytes of a sample.
template <class T>
std::string Encode(const T& sample);
// Throws std::runtime_error naming the type and what is wrong: bytes that
// do not parse, or a value the wire type cannot hold (a transfer code of
// 300 for a uint8).
template <class T>
T Decode(std::string_view bytes);

}  // namespace shoal::record
