#include "json_input.hpp"

#include <cmath>
#include <cstring>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::cli {

namespace {
// Marker strings standing for non-finite number tokens in the input.
constexpr const char* kNonFinitePrefix = "\x01nonfinite:";

// Replaces bare NaN / Infinity / -Infinity tokens outside strings by marker strings.
std::string protect_non_finite(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) {
        out += text[++i];
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      continue;
    }
    for (const char* token : {"-Infinity", "Infinity", "NaN"}) {
      const std::size_t len = std::char_traits<char>::length(token);
      if (text.compare(i, len, token) == 0) {
        out += std::string("\"\\u0001nonfinite:") + token + "\"";
        i += len - 1;
        goto next;
      }
    }
    out += c;
  next:;
  }
  return out;
}
}  // namespace

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(protect_non_finite(text));
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    const auto pos = what.find("syntax error");
    if (pos != std::string::npos) what = what.substr(pos);
    throw core::ConfigError(source + ": malformed JSON at byte " + std::to_string(e.byte) + ": " +
                            what);
  } catch (const nlohmann::json::exception& e) {
    // The parser's other refusals, a number too large for a double among them (found by
    // fuzzing: it was an internal error, exit 1).
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw core::ConfigError(source + ": malformed JSON: " + what);
  }
}

std::string describe(const nlohmann::json& value) {
  std::string s;
  if (value.is_string()) {
    const std::string& str = value.get_ref<const std::string&>();
    if (str.rfind(kNonFinitePrefix, 0) == 0) return str.substr(std::strlen(kNonFinitePrefix));
  }
  if (value.is_number_float()) return core::format_number(value.get<double>());
  s = value.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

void JsonNode::fail(const std::string& expected) const {
  throw core::ConfigError(path_.empty() ? "(top level)" : path_, describe(*v_), expected);
}

static std::string child_path(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}

JsonNode JsonNode::at(const std::string& key) const {
  expect_object();
  auto it = v_->find(key);
  if (it == v_->end()) {
    throw core::ConfigError(child_path(path_, key), "nothing (missing key)", "a value");
  }
  return JsonNode(*it, child_path(path_, key));
}

std::optional<JsonNode> JsonNode::find(const std::string& key) const {
  expect_object();
  auto it = v_->find(key);
  if (it == v_->end()) return std::nullopt;
  return JsonNode(*it, child_path(path_, key));
}

JsonNode JsonNode::operator[](std::size_t i) const {
  return JsonNode((*v_)[i], path_ + "[" + std::to_string(i) + "]");
}

bool JsonNode::is_number() const {
  return v_->is_number();
}

void JsonNode::expect_object(std::initializer_list<const char*> allowed) const {
  if (!v_->is_object()) fail("an object");
  if (allowed.size() == 0) return;
  for (auto it = v_->begin(); it != v_->end(); ++it) {
    bool ok = false;
    std::string names;
    for (const char* a : allowed) {
      ok = ok || it.key() == a;
      names += names.empty() ? a : std::string(", ") + a;
    }
    if (!ok) {
      throw core::ConfigError(child_path(path_, it.key()), describe(it.value()),
                              "no such key (known keys: " + names + ")");
    }
  }
}

void JsonNode::expect_array(long n) const {
  if (!v_->is_array()) {
    fail(n >= 0 ? "an array of " + std::to_string(n) + " elements" : "an array");
  }
  if (n >= 0 && static_cast<long>(v_->size()) != n) {
    fail("an array of " + std::to_string(n) + " elements");
  }
}

double JsonNode::finite_number() const {
  if (!v_->is_number()) fail("a finite number");
  const double d = v_->get<double>();
  if (!std::isfinite(d)) fail("a finite number");
  return d;
}

long long JsonNode::integer() const {
  if (v_->is_number_integer()) return v_->get<long long>();
  if (v_->is_number_float()) {
    const double d = v_->get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::abs(d) < 9e15) {
      return static_cast<long long>(d);
    }
  }
  fail("an integer");
}

bool JsonNode::boolean() const {
  if (!v_->is_boolean()) fail("true or false");
  return v_->get<bool>();
}

std::string JsonNode::choice(std::initializer_list<const char*> choices) const {
  std::string names;
  for (const char* c : choices) names += (names.empty() ? "\"" : ", \"") + std::string(c) + "\"";
  if (!v_->is_string()) fail("one of " + names);
  const std::string s = v_->get<std::string>();
  for (const char* c : choices) {
    if (s == c) return s;
  }
  fail("one of " + names);
}

}  // namespace saegt::cli
