// Error messages written into a caller's buffer without allocating (snprintf of a double may
// allocate in glibc): the step's refusals name the input and the entry.
#pragma once

#include <cstddef>

namespace nfdi {

class Message {
 public:
  Message(char* buffer, size_t size) : buf_(buffer), size_(size) {
    if (buf_ && size_) buf_[0] = '\0';
  }
  Message& text(const char* s);
  Message& integer(long v);
  Message& number(double v);  // 6 significant digits, "nan", "inf", "-inf"

 private:
  void put(char c);
  char* buf_;
  size_t size_, used_ = 0;
};

}  // namespace nfdi
