#include "message.hpp"

#include <cmath>

namespace nfdi {

void Message::put(char c) {
  if (!buf_ || used_ + 1 >= size_) return;
  buf_[used_++] = c;
  buf_[used_] = '\0';
}

Message& Message::text(const char* s) {
  while (s && *s) put(*s++);
  return *this;
}

Message& Message::integer(long v) {
  char digits[24];
  int count = 0;
  unsigned long u = v < 0 ? 0UL - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
  do {
    digits[count++] = static_cast<char>('0' + u % 10);
    u /= 10;
  } while (u && count < 24);
  if (v < 0) put('-');
  while (count) put(digits[--count]);
  return *this;
}

Message& Message::number(double v) {
  if (std::isnan(v)) return text("nan");
  if (std::isinf(v)) return text(v > 0 ? "inf" : "-inf");
  if (v < 0) {
    put('-');
    v = -v;
  }
  if (v == 0.0) return text("0");
  int e = static_cast<int>(std::floor(std::log10(v)));
  double mant = e < -300 ? (v * 1e300) / std::pow(10.0, e + 300) : v / std::pow(10.0, e);
  long digits = std::lround(mant * 1e5);  // d.ddddd
  if (digits >= 1000000) {
    digits /= 10;
    ++e;
  }
  put(static_cast<char>('0' + digits / 100000));
  put('.');
  for (long div = 10000; div; div /= 10) put(static_cast<char>('0' + (digits / div) % 10));
  if (e != 0) {
    put('e');
    integer(e);
  }
  return *this;
}

}  // namespace nfdi
