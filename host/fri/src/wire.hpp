#pragma once
// Protobuf wire primitives over a caller's buffer: a bounds-checked writer and reader. Internal to
// laprob_fri (codec_encode.cpp, codec_decode.cpp).

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "laprob/fri/codec.hpp"

namespace laprob::fri::wire {

/// Protobuf wire types.
enum class WireType : std::uint8_t {
  kVarint = 0,
  kFixed64 = 1,
  kLengthDelimited = 2,
  kStartGroup = 3,
  kEndGroup = 4,
  kFixed32 = 5,
};

/// Key of a field: number << 3 | wire type.
constexpr std::uint32_t key(std::uint32_t field, WireType type) {
  return (field << 3) | static_cast<std::uint32_t>(type);
}

/// Writes into a fixed buffer; on overflow it stops writing and remembers it.
class Writer {
 public:
  Writer(std::uint8_t* buffer, std::size_t capacity) : buffer_(buffer), capacity_(capacity) {}

  bool overflow() const { return overflow_; }
  std::size_t size() const { return pos_; }
  const std::uint8_t* data() const { return buffer_; }

  void varint(std::uint64_t value) {
    while (value >= 0x80) {
      byte(static_cast<std::uint8_t>(value | 0x80));
      value >>= 7;
    }
    byte(static_cast<std::uint8_t>(value));
  }
  void tag(std::uint32_t field, WireType type) { varint(key(field, type)); }
  void fixed64(std::uint64_t value) {
    for (int i = 0; i < 8; ++i) {
      byte(static_cast<std::uint8_t>(value >> (8 * i)));
    }
  }
  void uint32_field(std::uint32_t field, std::uint32_t value) {
    tag(field, WireType::kVarint);
    varint(value);
  }
  // int32 and enums: negative values are sign-extended to 64 bits (10 bytes), as protobuf does.
  void int32_field(std::uint32_t field, std::int32_t value) {
    tag(field, WireType::kVarint);
    varint(static_cast<std::uint64_t>(static_cast<std::int64_t>(value)));
  }
  void double_field(std::uint32_t field, double value) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    tag(field, WireType::kFixed64);
    fixed64(bits);
  }
  void bytes_field(std::uint32_t field, const char* data, std::size_t size) {
    tag(field, WireType::kLengthDelimited);
    varint(size);
    for (std::size_t i = 0; i < size; ++i) {
      byte(static_cast<std::uint8_t>(data[i]));
    }
  }

  // A submessage: key, a one-byte length slot, the content, then the length fixed up
  // (content moved when its length needs more than one varint byte).
  std::size_t begin_submessage(std::uint32_t field) {
    tag(field, WireType::kLengthDelimited);
    const std::size_t length_pos = pos_;
    byte(0);
    return length_pos;
  }
  void end_submessage(std::size_t length_pos) {
    if (overflow_) {
      return;
    }
    const std::size_t content_begin = length_pos + 1;
    const std::size_t content_size = pos_ - content_begin;
    std::size_t length_bytes = 1;
    for (std::size_t v = content_size; v >= 0x80; v >>= 7) {
      ++length_bytes;
    }
    if (length_bytes > 1) {
      const std::size_t extra = length_bytes - 1;
      if (pos_ + extra > capacity_) {
        overflow_ = true;
        return;
      }
      std::memmove(buffer_ + content_begin + extra, buffer_ + content_begin, content_size);
      pos_ += extra;
    }
    std::size_t p = length_pos;
    std::size_t v = content_size;
    while (v >= 0x80) {
      buffer_[p++] = static_cast<std::uint8_t>(v | 0x80);
      v >>= 7;
    }
    buffer_[p] = static_cast<std::uint8_t>(v);
  }

 private:
  void byte(std::uint8_t b) {
    if (pos_ >= capacity_) {
      overflow_ = true;
      return;
    }
    buffer_[pos_++] = b;
  }

  std::uint8_t* buffer_;
  std::size_t capacity_;
  std::size_t pos_ = 0;
  bool overflow_ = false;
};

/// Reads one message (or submessage) region [p, end) of a datagram that ends at datagram_end.
class Reader {
 public:
  Reader(const std::uint8_t* begin, const std::uint8_t* end, const std::uint8_t* datagram_end)
      : p_(begin), end_(end), datagram_end_(datagram_end) {}

  bool at_end() const { return p_ >= end_; }
  const std::uint8_t* position() const { return p_; }
  /// Where the key read last by tag() began.
  const std::uint8_t* last_tag_start() const { return tag_start_; }

  // Running out of this region: the datagram was cut short when the region is the datagram's
  // tail, else a submessage's content is inconsistent with its declared length.
  DecodeStatus overrun() const {
    return end_ == datagram_end_ ? DecodeStatus::kTruncated : DecodeStatus::kNestedLengthOverrun;
  }

  DecodeStatus varint(std::uint64_t* value) {
    std::uint64_t result = 0;
    for (int i = 0; i < 10; ++i) {
      if (p_ >= end_) {
        return overrun();
      }
      const std::uint8_t b = *p_++;
      if (i == 9 && b > 1) {
        return DecodeStatus::kVarintTooLong;
      }
      result |= static_cast<std::uint64_t>(b & 0x7f) << (7 * i);
      if ((b & 0x80) == 0) {
        *value = result;
        return DecodeStatus::kOk;
      }
    }
    return DecodeStatus::kVarintTooLong;
  }

  DecodeStatus tag(std::uint32_t* field, WireType* type) {
    tag_start_ = p_;
    std::uint64_t k = 0;
    const DecodeStatus s = varint(&k);
    if (s != DecodeStatus::kOk) {
      return s;
    }
    const std::uint64_t t = k & 7u;
    const std::uint64_t f = k >> 3;
    if (t == 6 || t == 7) {
      return DecodeStatus::kInvalidWireType;
    }
    if (f == 0 || f > 0x1fffffffu) {
      return DecodeStatus::kInvalidFieldNumber;
    }
    *field = static_cast<std::uint32_t>(f);
    *type = static_cast<WireType>(t);
    return DecodeStatus::kOk;
  }

  DecodeStatus fixed(std::size_t bytes, std::uint64_t* value) {
    if (static_cast<std::size_t>(end_ - p_) < bytes) {
      return overrun();
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < bytes; ++i) {
      v |= static_cast<std::uint64_t>(p_[i]) << (8 * i);
    }
    p_ += bytes;
    *value = v;
    return DecodeStatus::kOk;
  }

  DecodeStatus double_value(double* value) {
    std::uint64_t bits = 0;
    const DecodeStatus s = fixed(8, &bits);
    if (s == DecodeStatus::kOk) {
      std::memcpy(value, &bits, sizeof bits);
    }
    return s;
  }

  // The content of a length-delimited field as a sub-reader.
  DecodeStatus length_delimited(Reader* sub) {
    std::uint64_t length = 0;
    const DecodeStatus s = varint(&length);
    if (s != DecodeStatus::kOk) {
      return s;
    }
    if (length > static_cast<std::uint64_t>(end_ - p_)) {
      return overrun();
    }
    const std::uint8_t* sub_end = p_ + length;
    // A region ending exactly where the datagram ends keeps reporting truncation as such.
    *sub = Reader(p_, sub_end, datagram_end_);
    p_ = sub_end;
    return DecodeStatus::kOk;
  }

  // Skips a field of any wire type whose key was just read.
  DecodeStatus skip(std::uint32_t field, WireType type, int depth = 0) {
    switch (type) {
      case WireType::kVarint: {
        std::uint64_t ignored = 0;
        return varint(&ignored);
      }
      case WireType::kFixed64: {
        std::uint64_t ignored = 0;
        return fixed(8, &ignored);
      }
      case WireType::kFixed32: {
        std::uint64_t ignored = 0;
        return fixed(4, &ignored);
      }
      case WireType::kLengthDelimited: {
        Reader ignored(nullptr, nullptr, nullptr);
        return length_delimited(&ignored);
      }
      case WireType::kStartGroup: {
        if (depth >= 16) {
          return DecodeStatus::kNestingTooDeep;
        }
        while (true) {
          if (at_end()) {
            return overrun();
          }
          std::uint32_t f = 0;
          WireType t = WireType::kVarint;
          DecodeStatus s = tag(&f, &t);
          if (s != DecodeStatus::kOk) {
            return s;
          }
          if (t == WireType::kEndGroup) {
            return f == field ? DecodeStatus::kOk : DecodeStatus::kInvalidFieldNumber;
          }
          s = skip(f, t, depth + 1);
          if (s != DecodeStatus::kOk) {
            return s;
          }
        }
      }
      case WireType::kEndGroup:
        return DecodeStatus::kInvalidWireType;
    }
    return DecodeStatus::kInvalidWireType;
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  const std::uint8_t* datagram_end_;
  const std::uint8_t* tag_start_ = nullptr;
};

}  // namespace laprob::fri::wire
