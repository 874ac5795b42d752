// SHA-256 (FIPS 180-4), for the robot's fingerprint and the URDF text's digest.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace nfdi {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t size);
  void update(const std::string& text) { update(text.data(), text.size()); }
  std::string hexdigest();  // finishes the hash: call once

 private:
  void block(const unsigned char* p);
  uint32_t h_[8];
  unsigned char buffer_[64];
  size_t used_ = 0;
  uint64_t length_ = 0;  // bytes
};

}  // namespace nfdi
