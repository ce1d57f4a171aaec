// A small typed reader of ROS 2's CDR payloads (XCDR1, as rmw serialises ROS messages into .db3
// bags): a 4-byte encapsulation header (0x00 0x01 little-endian, 0x00 0x00 big-endian), then the
// fields, each primitive aligned to its size (at most 8) from the end of the header; strings are a
// uint32 length including the NUL, then the bytes; sequences a uint32 count, then the elements.
// Every read is bounds-checked; a sequence longer than the bytes left is refused before anything
// is allocated. One decoder per message type the importer reads (docs/io.md, "ROS 2 bags").
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/core/error.hpp"
#include "common/core/robot_log.hpp"
#include "ground_app/importer/point_cloud2.hpp"

namespace terramesh::importer {

// Each decodes one message; record_ns is left for the caller. InvalidArgument names the field.
Result<ImuMessage> DecodeCdrImu(std::span<const uint8_t> bytes);
Result<MagneticFieldMessage> DecodeCdrMagneticField(std::span<const uint8_t> bytes);
Result<NavSatFixMessage> DecodeCdrNavSatFix(std::span<const uint8_t> bytes);
Result<OdometryMessage> DecodeCdrOdometry(std::span<const uint8_t> bytes);
Result<TwistMessage> DecodeCdrTwistStamped(std::span<const uint8_t> bytes);
Result<std::vector<TransformMessage>> DecodeCdrTfMessage(std::span<const uint8_t> bytes);
Result<StampedCloud> DecodeCdrPointCloud2(std::span<const uint8_t> bytes);

}  // namespace terramesh::importer
