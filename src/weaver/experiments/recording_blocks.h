#pragma once
/// The typed binary blocks of recording.json and the strict readers of its keys
/// (docs/recording.md "Blocks"): shared by the recording's writer and reader
/// (recording.cc, recording_poses.cc). Every reader names the key path of what is missing or
/// wrong; nothing here is part of the public interface.

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "weaver/experiments/base64.h"

namespace weaver::experiments::recording_blocks {

using nlohmann::json;

static_assert(std::endian::native == std::endian::little,
              "recording blocks are written as the machine's bytes: little-endian only");

/// The "dtype" of a block of T (docs/recording.md "Blocks").
template <class T>
constexpr const char* DtypeName() {
  if constexpr (std::is_same_v<T, float>) {
    return "f32";
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return "i32";
  } else if constexpr (std::is_same_v<T, std::int16_t>) {
    return "i16";
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    return "u16";
  } else {
    static_assert(std::is_same_v<T, std::uint8_t>, "no dtype for this type");
    return "u8";
  }
}

/// A typed binary block: {"dtype", "shape", "b64"} (docs/recording.md "Blocks").
template <class T>
json Block(const std::vector<T>& values, const std::vector<std::size_t>& shape) {
  std::size_t n = 1;
  for (std::size_t s : shape) n *= s;
  if (n != values.size()) {
    throw std::logic_error("recording block of " + std::to_string(values.size()) +
                           " values for shape of " + std::to_string(n));
  }
  return json{{"dtype", DtypeName<T>()},
              {"shape", shape},
              {"b64", EncodeBase64(values.data(), values.size() * sizeof(T))}};
}

/// Whether `v` is written as an integer that T holds (nlohmann's get<T> casts any number: a
/// fraction is cut, a float beyond T's range is undefined behaviour).
template <class T>
bool FitsInteger(const json& v) {
  if (v.is_number_unsigned()) return std::in_range<T>(v.get<std::uint64_t>());
  if (v.is_number_integer()) return std::in_range<T>(v.get<std::int64_t>());
  return false;
}

/// Reads a value of `j` at `key`, naming the key path when it is absent or of the wrong type.
template <class T>
T Get(const json& j, const std::string& key, const std::string& path) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::runtime_error("recording: missing key '" + path + key + "'");
  }
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (j.at(key).is_number() && !FitsInteger<T>(j.at(key))) {
      throw std::runtime_error("recording: key '" + path + key + "' is not an integer in [" +
                               std::to_string(std::numeric_limits<T>::min()) + ", " +
                               std::to_string(std::numeric_limits<T>::max()) + "] (" +
                               j.at(key).dump().substr(0, 40) + ")");
    }
  }
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw std::runtime_error("recording: key '" + path + key + "' has the wrong type (" +
                             j.at(key).dump().substr(0, 40) + ")");
  }
}

inline const json& Sub(const json& j, const std::string& key, const std::string& path) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::runtime_error("recording: missing key '" + path + key + "'");
  }
  return j.at(key);
}

/// Decodes block `key` of `j`, checking its dtype and that it holds `expected` values (or any
/// count when expected is npos).
template <class T>
std::vector<T> ReadBlock(const json& j, const std::string& key, const std::string& path,
                         std::size_t expected = std::string::npos) {
  const json& b = Sub(j, key, path);
  const std::string where = path + key;
  const std::string dtype = Get<std::string>(b, "dtype", where + ".");
  const char* want = DtypeName<T>();
  if (dtype != want) {
    throw std::runtime_error("recording: block '" + where + "' has dtype '" + dtype +
                             "', expected '" + want + "'");
  }
  const std::vector<std::uint8_t> bytes = DecodeBase64(Get<std::string>(b, "b64", where + "."));
  if (bytes.size() % sizeof(T) != 0) {
    throw std::runtime_error("recording: block '" + where + "' is not a whole number of values");
  }
  std::vector<T> out(bytes.size() / sizeof(T));
  if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  const json& shape = Sub(b, "shape", where + ".");
  if (!shape.is_array() || !std::all_of(shape.begin(), shape.end(), FitsInteger<std::size_t>)) {
    throw std::runtime_error("recording: key '" + where + ".shape' is not a list of sizes (" +
                             shape.dump().substr(0, 40) + ")");
  }
  std::size_t n = 1;
  for (const json& s : shape) n *= s.get<std::size_t>();
  if (n != out.size() || (expected != std::string::npos && out.size() != expected)) {
    throw std::runtime_error("recording: block '" + where + "' holds " +
                             std::to_string(out.size()) + " values, expected " +
                             std::to_string(expected != std::string::npos ? expected : n));
  }
  return out;
}

template <std::size_t N>
std::array<double, N> ToArray(const json& j, const std::string& key, const std::string& path) {
  const auto v = Get<std::vector<double>>(j, key, path);
  if (v.size() != N) {
    throw std::runtime_error("recording: key '" + path + key + "' needs " + std::to_string(N) +
                             " numbers, has " + std::to_string(v.size()));
  }
  std::array<double, N> a{};
  std::copy(v.begin(), v.end(), a.begin());
  return a;
}

}  // namespace weaver::experiments::recording_blocks
