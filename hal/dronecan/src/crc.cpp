#include "rov/dronecan/bits.hpp"

namespace rov::dronecan {

namespace {

constexpr std::uint16_t kPoly = 0x1021U;

struct CrcTable {
  std::uint16_t v[256];
};

constexpr CrcTable make_table() {
  CrcTable t{};
  for (unsigned i = 0; i < 256U; ++i) {
    auto crc = static_cast<std::uint16_t>(i << 8U);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000U) != 0U ? static_cast<std::uint16_t>((crc << 1U) ^ kPoly)
                                  : static_cast<std::uint16_t>(crc << 1U);
    }
    t.v[i] = crc;
  }
  return t;
}

constexpr CrcTable kTable = make_table();

}  // namespace

std::uint16_t crc16_add(std::uint16_t crc, const std::uint8_t* data, std::size_t len) {
  for (std::size_t i = 0; i < len; ++i) {
    const auto index = static_cast<std::uint8_t>((crc >> 8U) ^ data[i]);
    crc = static_cast<std::uint16_t>((crc << 8U) ^ kTable.v[index]);
  }
  return crc;
}

std::uint16_t crc16_signature_seed(std::uint64_t data_type_signature) {
  std::uint8_t bytes[8];
  for (unsigned i = 0; i < 8U; ++i) bytes[i] = static_cast<std::uint8_t>((data_type_signature >> (8U * i)) & 0xFFU);
  return crc16_add(kCrcInitial, bytes, sizeof bytes);
}

}  // namespace rov::dronecan
