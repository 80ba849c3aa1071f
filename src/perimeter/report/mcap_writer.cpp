// SPDX-License-Identifier: MIT
#include "perimeter/report/mcap_writer.hpp"

#include <algorithm>
#include <array>

#include "perimeter/core/error.hpp"

namespace perimeter::report {

namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";  // 8 bytes (+ the literal's NUL)

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian serialisation into a byte string.
void u8(std::string& b, std::uint8_t v) { b.push_back(static_cast<char>(v)); }
void u16(std::string& b, std::uint16_t v) {
  for (int k = 0; k < 2; ++k) b.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}
void u32(std::string& b, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}
void u64(std::string& b, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) b.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}
void str(std::string& b, std::string_view s) {
  u32(b, static_cast<std::uint32_t>(s.size()));
  b.append(s);
}
// A record: opcode, uint64 content length, content.
std::string record(std::uint8_t op, const std::string& content) {
  std::string r;
  r.reserve(9 + content.size());
  u8(r, op);
  u64(r, content.size());
  r += content;
  return r;
}

std::string schema_record(std::uint16_t id, const std::string& name, const std::string& encoding,
                          const std::string& data) {
  std::string c;
  u16(c, id);
  str(c, name);
  str(c, encoding);
  str(c, data);  // uint32 length + bytes
  return record(kSchema, c);
}

std::string channel_record(std::uint16_t id, std::uint16_t schema_id, const std::string& topic,
                           const std::string& encoding, const std::map<std::string, std::string>& metadata) {
  std::string c;
  u16(c, id);
  u16(c, schema_id);
  str(c, topic);
  str(c, encoding);
  std::string m;  // Map<string, string>: uint32 byte length + (key, value) entries
  for (const auto& [k, v] : metadata) {
    str(m, k);
    str(m, v);
  }
  u32(c, static_cast<std::uint32_t>(m.size()));
  c += m;
  return record(kChannel, c);
}

const std::array<std::uint32_t, 256>& crc_table() {
  static const std::array<std::uint32_t, 256> t = [] {
    std::array<std::uint32_t, 256> a{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      a[i] = c;
    }
    return a;
  }();
  return t;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) noexcept {
  const auto& t = crc_table();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t k = 0; k < size; ++k) crc = t[(crc ^ p[k]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

McapWriter::McapWriter(std::filesystem::path path, Options options)
    : path_(std::move(path)), partial_(path_.string() + ".partial"), options_(std::move(options)) {
  file_ = std::fopen(partial_.c_str(), "wb");
  if (!file_) throw InputError(path_.string() + ": cannot write");
  put(std::string(kMagic, 8));
  std::string h;
  str(h, options_.profile);
  str(h, options_.library);
  put(record(kHeader, h));
}

McapWriter::~McapWriter() {
  if (file_) {
    std::fclose(file_);
    std::error_code ec;
    std::filesystem::remove(partial_, ec);
  }
}

void McapWriter::put(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) failed_ = true;
  if (!data_section_done_) data_crc_ = crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schemas_.push_back({id, std::string(name), std::string(encoding), std::string(data)});
  pending_schemas_.push_back(id);
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic,
                                      std::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size()) throw InputError("MCAP: channel '" + std::string(topic) + "': unknown schema id");
  const auto id = static_cast<std::uint16_t>(channels_.size());
  channels_.push_back({id, schema_id, std::string(topic), std::string(message_encoding), metadata});
  pending_channels_.push_back(id);
  return id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                               std::string_view data) {
  if (channel_id >= channels_.size()) throw InputError("MCAP: message on an unknown channel");
  // Schemas and channels enter the file before the first message that may use them.
  for (const auto id : pending_schemas_) {
    const Schema& s = schemas_[id - 1];
    chunk_ += schema_record(s.id, s.name, s.encoding, s.data);
  }
  for (const auto id : pending_channels_) {
    const Channel& c = channels_[id];
    chunk_ += channel_record(c.id, c.schema_id, c.topic, c.encoding, c.metadata);
  }
  pending_schemas_.clear();
  pending_channels_.clear();

  Channel& ch = channels_[channel_id];
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());  // offset within the chunk's records
  std::string c;
  c.reserve(22 + data.size());
  u16(c, channel_id);
  u32(c, ch.sequence++);
  u64(c, log_time);
  u64(c, publish_time);
  c.append(data);  // the rest of the record: no length prefix
  chunk_ += record(kMessage, c);
  ++ch.count;
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  if (message_count_ == 0) start_time_ = end_time_ = log_time;
  start_time_ = std::min(start_time_, log_time);
  end_time_ = std::max(end_time_, log_time);
  ++message_count_;
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  const std::uint64_t chunk_offset = offset_;
  std::string c;
  u64(c, chunk_start_);
  u64(c, chunk_end_);
  u64(c, chunk_.size());                           // uncompressed_size
  u32(c, crc32(chunk_.data(), chunk_.size()));    // uncompressed_crc
  str(c, "");                                      // compression: none
  u64(c, chunk_.size());                           // records: uint64 length + bytes
  c += chunk_;
  const std::string chunk_record = record(kChunk, c);
  put(chunk_record);

  // One MessageIndex per channel with messages here: (log_time, offset) pairs.
  const std::uint64_t index_start = offset_;
  std::string offsets;  // Map<uint16, uint64>: channel -> MessageIndex file offset
  for (const auto& [channel, entries] : chunk_index_) {
    u16(offsets, channel);
    u64(offsets, offset_);
    std::string m;
    u16(m, channel);
    u32(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      u64(m, t);
      u64(m, off);
    }
    put(record(kMessageIndex, m));
  }
  const std::uint64_t index_length = offset_ - index_start;

  std::string ci;
  u64(ci, chunk_start_);
  u64(ci, chunk_end_);
  u64(ci, chunk_offset);
  u64(ci, chunk_record.size());  // chunk_length: the whole record
  u32(ci, static_cast<std::uint32_t>(offsets.size()));
  ci += offsets;
  u64(ci, index_length);
  str(ci, "");
  u64(ci, chunk_.size());  // compressed_size
  u64(ci, chunk_.size());  // uncompressed_size
  chunk_indexes_.push_back(record(kChunkIndex, ci));

  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
  chunk_start_ = chunk_end_ = 0;
}

void McapWriter::close() {
  if (!file_) throw InputError(path_.string() + ": MCAP writer already closed");
  // Schemas/channels without messages still belong in the data section.
  if (!pending_schemas_.empty() || !pending_channels_.empty()) {
    for (const auto id : pending_schemas_) {
      const Schema& s = schemas_[id - 1];
      chunk_ += schema_record(s.id, s.name, s.encoding, s.data);
    }
    for (const auto id : pending_channels_) {
      const Channel& c = channels_[id];
      chunk_ += channel_record(c.id, c.schema_id, c.topic, c.encoding, c.metadata);
    }
    pending_schemas_.clear();
    pending_channels_.clear();
  }
  flush_chunk();
  std::string de;
  u32(de, data_crc_);  // CRC of every byte before this record
  data_section_done_ = true;
  put(record(kDataEnd, de));

  // Summary section, in groups of one opcode each.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::array<std::uint64_t, 3>> groups;  // opcode, start, length
  auto group = [&](std::uint8_t op, const std::string& bytes) {
    if (bytes.empty()) return;
    groups.push_back({op, summary_start + summary.size(), bytes.size()});
    summary += bytes;
  };
  std::string g;
  for (const Schema& s : schemas_) g += schema_record(s.id, s.name, s.encoding, s.data);
  group(kSchema, g);
  g.clear();
  for (const Channel& c : channels_) g += channel_record(c.id, c.schema_id, c.topic, c.encoding, c.metadata);
  group(kChannel, g);
  std::string st;
  u64(st, message_count_);
  u16(st, static_cast<std::uint16_t>(schemas_.size()));
  u32(st, static_cast<std::uint32_t>(channels_.size()));
  u32(st, 0);  // attachments
  u32(st, 0);  // metadata
  u32(st, static_cast<std::uint32_t>(chunk_indexes_.size()));
  u64(st, start_time_);
  u64(st, end_time_);
  std::string counts;  // Map<uint16, uint64>
  for (const Channel& c : channels_) {
    u16(counts, c.id);
    u64(counts, c.count);
  }
  u32(st, static_cast<std::uint32_t>(counts.size()));
  st += counts;
  group(kStatistics, record(kStatistics, st));
  g.clear();
  for (const auto& r : chunk_indexes_) g += r;
  group(kChunkIndex, g);
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [op, start, length] : groups) {
    std::string so;
    u8(so, static_cast<std::uint8_t>(op));
    u64(so, start);
    u64(so, length);
    summary += record(kSummaryOffset, so);
  }
  // Footer; summary_crc covers the summary (and summary offset) sections and
  // the footer up to the CRC field itself.
  std::string footer;
  u8(footer, kFooter);
  u64(footer, 8 + 8 + 4);
  u64(footer, summary_start);
  u64(footer, summary_offset_start);
  std::uint32_t crc = crc32(summary.data(), summary.size());
  crc = crc32(footer.data(), footer.size(), crc);
  u32(footer, crc);
  put(summary);
  put(footer);
  put(std::string(kMagic, 8));
  const bool ok = std::fclose(file_) == 0 && !failed_;
  file_ = nullptr;
  std::error_code ec;
  if (ok) std::filesystem::rename(partial_, path_, ec);
  if (!ok || ec) {
    std::filesystem::remove(partial_, ec);
    throw InputError(path_.string() + ": cannot write");
  }
}

}  // namespace perimeter::report
