// SPDX-License-Identifier: MIT
#pragma once
// A small writer of MCAP files (https://mcap.dev/spec, format version 0,
// magic "\x89MCAP0\r\n"), enough for Foxglove / Lichtblick to open a run:
//
//   Magic Header  [Chunk MessageIndex...]...  DataEnd
//   Summary: Schema... Channel... Statistics ChunkIndex...
//   SummaryOffset (one per group)  Footer  Magic
//
// Records are opcode (uint8), content length (uint64), content; integers
// little-endian; a string is uint32 byte length + UTF-8 bytes; byte arrays
// are uint32 (Schema.data) or uint64 (Chunk.records) length + bytes; a map
// or array is uint32 byte length + its entries. Schema and Channel records
// go into the chunk being filled (before the first message that needs them)
// and again into the summary. Chunks are uncompressed (compression "") with
// their CRC-32; the data section CRC and the summary CRC are written too.
// Opcodes: Header 0x01, Footer 0x02, Schema 0x03, Channel 0x04, Message 0x05,
// Chunk 0x06, MessageIndex 0x07, ChunkIndex 0x08, Statistics 0x0B,
// SummaryOffset 0x0E, DataEnd 0x0F.
//
// The file is written under FILE.partial and renamed by close(); a writer
// destroyed without close() removes it.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace perimeter::report {

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), as MCAP uses.
/// Continue a running CRC by passing the previous result as `crc`.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0) noexcept;

class McapWriter {
 public:
  struct Options {
    std::string profile;                 ///< Header.profile ("" : none)
    std::string library = "perimeter";  ///< Header.library
    std::size_t chunk_size = 4u << 20;  ///< a chunk is closed once its records pass this [bytes]
  };

  /// Opens `path` (as path + ".partial"). Throws perimeter::InputError when
  /// it cannot be written.
  McapWriter(std::filesystem::path path, Options options);
  explicit McapWriter(std::filesystem::path path) : McapWriter(std::move(path), Options{}) {}
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema; returns its id (1, 2, ...; 0 is reserved for "no schema").
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);

  /// A channel on `topic` whose messages use `schema_id` (0: none); returns its id.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});

  /// One message; `log_time` and `publish_time` in ns. The sequence number
  /// counts the channel's messages from 0.
  void write_message(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                     std::string_view data);

  /// Writes the summary and footer and renames the file into place.
  /// Throws perimeter::InputError when writing failed.
  void close();

  std::uint64_t message_count() const noexcept { return message_count_; }

 private:
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    std::uint32_t sequence = 0;
    std::uint64_t count = 0;
  };
  void put(const std::string& bytes);  // to the file, keeping the data-section CRC
  void flush_chunk();

  std::filesystem::path path_, partial_;
  Options options_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;       // bytes written to the file
  std::uint32_t data_crc_ = 0;     // CRC of the data section so far
  bool data_section_done_ = false;
  bool failed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::uint16_t> pending_schemas_, pending_channels_;  // not yet in a chunk
  // The chunk being filled.
  std::string chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // (time, offset)
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<std::string> chunk_indexes_;  // ChunkIndex records, for the summary
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
};

}  // namespace perimeter::report
