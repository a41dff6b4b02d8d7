// Integrity check of the zip container LibTorch writes its archives in (checkpoint.pt,
// policy.pt), done before LibTorch parses any of it: LibTorch's reader skips the CRC-32 that
// every zip entry carries, so a flipped byte inside a tensor would load silently, and its
// parser is not made for arbitrary bytes. The check reads the central directory and every
// local header, checks that every entry lies inside the file without overlapping another, and
// the CRC-32 of every stored entry (all tensors and pickled values; the few deflated
// TorchScript source entries are bounds-checked only: checking them needs an inflater). Any
// inconsistency is refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

namespace auvtrack::rl {

// CRC-32 (ISO-HDLC, the zip and zlib one) of `bytes`, continuing from `crc` (0 to start).
std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes);

// Reads `size` bytes at `offset` into `out`; returns false when they are not all there.
using ByteReader = std::function<bool(std::uint64_t offset, std::size_t size, std::uint8_t* out)>;

// Throws std::runtime_error saying what is wrong ("entry 'x/data/3' fails its CRC-32 check",
// "truncated: no zip end record", ...) unless the `total_size` bytes behind `read` are a
// complete zip archive whose entries are consistent and whose stored entries match their
// CRC-32.
// The message does not name the file: callers prefix it.
void verify_zip_archive(const ByteReader& read, std::uint64_t total_size);
void verify_zip_archive(std::span<const std::uint8_t> bytes);

}  // namespace auvtrack::rl
