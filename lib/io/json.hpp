// A minimal ordered JSON object writer for summary.json (no external dependency).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace rf {

class JsonObject {
 public:
  JsonObject &Add(const std::string &key, double value);
  JsonObject &Add(const std::string &key, long long value);
  JsonObject &Add(const std::string &key, int value) { return Add(key, (long long)value); }
  JsonObject &Add(const std::string &key, bool value);
  JsonObject &Add(const std::string &key, const std::string &value);
  JsonObject &Add(const std::string &key, const char *value) { return Add(key, std::string(value)); }
  JsonObject &Add(const std::string &key, const JsonObject &value);
  JsonObject &Add(const std::string &key, const std::vector<double> &values);
  JsonObject &AddNull(const std::string &key);
  bool Empty() const { return entries_.empty(); }

  std::string Dump(int indent = 0) const;

 private:
  // Each value is kept already serialised; nested objects are serialised with
  // their own indentation when dumped.
  struct Entry {
    std::string key;
    std::string scalar;          // serialised scalar, when not an object
    std::vector<JsonObject> obj; // one element when the value is an object
  };
  std::vector<Entry> entries_;
};

std::string JsonEscape(const std::string &s);
std::string JsonNumber(double x);  // NaN and infinities become null

}  // namespace rf
