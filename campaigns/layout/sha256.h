#pragma once
// SHA-256 (FIPS 180-4) of a byte string as 64 lower-case hex digits, through OpenSSL's libcrypto
// (the Debian libssl3 that HDF5 already links). Throws std::runtime_error if libcrypto fails.
#include <string>
#include <string_view>

namespace rotorsweep::campaigns {

std::string Sha256Hex(std::string_view bytes);

/// SHA-256 of the file at `path`, read in pieces. Throws std::runtime_error if it cannot be read.
std::string Sha256FileHex(const std::string& path);

}  // namespace rotorsweep::campaigns
