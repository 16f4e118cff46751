#include "io/json.hpp"

#include <cmath>
#include <cstdio>

namespace rf {

std::string JsonEscape(const std::string &s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if ((unsigned char)c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", (unsigned)c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string JsonNumber(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

JsonObject &JsonObject::Add(const std::string &key, double value) {
  entries_.push_back({key, JsonNumber(value), {}});
  return *this;
}
JsonObject &JsonObject::Add(const std::string &key, long long value) {
  entries_.push_back({key, std::to_string(value), {}});
  return *this;
}
JsonObject &JsonObject::Add(const std::string &key, bool value) {
  entries_.push_back({key, value ? "true" : "false", {}});
  return *this;
}
JsonObject &JsonObject::Add(const std::string &key, const std::string &value) {
  entries_.push_back({key, JsonEscape(value), {}});
  return *this;
}
JsonObject &JsonObject::Add(const std::string &key, const JsonObject &value) {
  entries_.push_back({key, "", {value}});
  return *this;
}
JsonObject &JsonObject::Add(const std::string &key, const std::vector<double> &values) {
  std::string s = "[";
  for (size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + JsonNumber(values[i]);
  entries_.push_back({key, s + "]", {}});
  return *this;
}
JsonObject &JsonObject::AddNull(const std::string &key) {
  entries_.push_back({key, "null", {}});
  return *this;
}

std::string JsonObject::Dump(int indent) const {
  if (entries_.empty()) return "{}";
  const std::string pad(indent + 2, ' ');
  std::string out = "{\n";
  for (size_t i = 0; i < entries_.size(); ++i) {
    const Entry &e = entries_[i];
    out += pad + JsonEscape(e.key) + ": ";
    out += e.obj.empty() ? e.scalar : e.obj.front().Dump(indent + 2);
    out += (i + 1 < entries_.size()) ? ",\n" : "\n";
  }
  return out + std::string(indent, ' ') + "}";
}

}  // namespace rf
