#pragma once
/// Base64 (RFC 4648, with padding): the binary blocks of recording.json and the pictures
/// inlined in report.html.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace weaver::experiments {

/// Base64 of raw bytes.
std::string EncodeBase64(const void* data, std::size_t size);
/// Raw bytes of Base64 text; throws std::runtime_error on a character outside the alphabet
/// (naming its offset) or a length that is not a multiple of 4.
std::vector<std::uint8_t> DecodeBase64(const std::string& text);

}  // namespace weaver::experiments
