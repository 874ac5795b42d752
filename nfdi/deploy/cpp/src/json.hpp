// A small JSON reader for the data file (RFC 8259: objects, arrays, strings, numbers, true,
// false, null). Numbers are parsed with std::from_chars, which rounds correctly and ignores the
// locale: a float Python wrote with repr() reads back bit for bit. Used at construction only (it allocates).
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace nfdi {

struct JsonError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Json {
 public:
  enum class Kind { Null, Bool, Number, String, Array, Object };

  static Json parse(const std::string& text);  // throws JsonError (line and column)

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::Null; }
  bool is_number() const { return kind_ == Kind::Number; }
  bool is_string() const { return kind_ == Kind::String; }
  bool is_array() const { return kind_ == Kind::Array; }
  bool is_object() const { return kind_ == Kind::Object; }
  bool is_bool() const { return kind_ == Kind::Bool; }
  bool is_integer() const { return kind_ == Kind::Number && integer_; }

  // Typed access; `where` names the value in the message of the JsonError they throw.
  double number(const std::string& where) const;
  bool boolean(const std::string& where) const;
  const std::string& string(const std::string& where) const;
  const std::vector<Json>& array(const std::string& where) const;
  bool has(const std::string& key) const;
  const Json& at(const std::string& key, const std::string& where) const;  // object member
  const std::vector<std::string>& keys() const { return keys_; }           // in file order
  std::string describe() const;  // a short text of the value, for messages

 private:
  Kind kind_ = Kind::Null;
  bool bool_ = false;
  bool integer_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<Json> items_;
  std::vector<std::string> keys_;
  std::map<std::string, size_t> index_;
  friend class JsonParser;
};

}  // namespace nfdi
