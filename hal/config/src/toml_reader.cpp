#include "rov/config/toml_reader.hpp"

#include <toml++/toml.h>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace rov::config {

struct TomlReader::Impl {
  toml::table root;
};

TomlReader::TomlReader(std::string path) : path_(std::move(path)), impl_(new Impl) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path_, ec)) {
    error_ = path_ + ": cannot read: no such file";
    return;
  }
  toml::parse_result res = toml::parse_file(path_);
  if (!res) {
    const auto& err = res.error();
    error_ =
        path_ + ":" + std::to_string(err.source().begin.line) + ": syntax error: " + std::string(err.description());
    return;
  }
  impl_->root = std::move(res).table();
}

TomlReader::~TomlReader() { delete impl_; }

const toml::table* TomlReader::root() const { return &impl_->root; }

void TomlReader::fail(const toml::node* at, const std::string& key, const std::string& message) {
  if (!error_.empty()) return;
  const std::uint32_t line = at != nullptr ? at->source().begin.line : 0U;
  error_ = path_ + ":" + std::to_string(line) + ": " + key + ": " + message;
}

namespace {
std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}
}  // namespace

std::uint32_t TomlReader::line_of(const toml::table& t, const std::string& key) const {
  if (const toml::node* n = t.get(key)) return n->source().begin.line;
  return t.source().begin.line;
}

const toml::table* TomlReader::table(const toml::table& t, const std::string& prefix, const std::string& key,
                                     bool required) {
  const toml::node* n = t.get(key);
  if (n == nullptr) {
    if (required) fail(&t, join(prefix, key), "missing table");
    return nullptr;
  }
  if (!n->is_table()) {
    fail(n, join(prefix, key), "must be a table");
    return nullptr;
  }
  return n->as_table();
}

std::vector<const toml::table*> TomlReader::tables(const toml::table& t, const std::string& prefix,
                                                   const std::string& key, bool required) {
  std::vector<const toml::table*> out;
  const toml::node* n = t.get(key);
  if (n == nullptr) {
    if (required) fail(&t, join(prefix, key), "missing (an array of tables, [[" + key + "]])");
    return out;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables()) {
    fail(n, join(prefix, key), "must be an array of tables ([[" + key + "]])");
    return out;
  }
  for (const toml::node& e : *a) out.push_back(e.as_table());
  return out;
}

double TomlReader::number(const toml::table& t, const std::string& prefix, const std::string& key,
                          std::optional<double> dflt, double min, double max) {
  const toml::node* n = t.get(key);
  const std::string name = join(prefix, key);
  if (n == nullptr) {
    if (!dflt) fail(&t, name, "missing");
    return dflt.value_or(0.0);
  }
  std::optional<double> v;
  if (n->is_floating_point() || n->is_integer()) v = n->value<double>();
  if (!v) {
    fail(n, name, "must be a number");
    return dflt.value_or(0.0);
  }
  if (!std::isfinite(*v) || *v < min || *v > max) {
    fail(n, name, "out of range [" + fmt(min) + ", " + fmt(max) + "]: " + fmt(*v));
    return dflt.value_or(0.0);
  }
  return *v;
}

std::int64_t TomlReader::integer(const toml::table& t, const std::string& prefix, const std::string& key,
                                 std::optional<std::int64_t> dflt, std::int64_t min, std::int64_t max) {
  const toml::node* n = t.get(key);
  const std::string name = join(prefix, key);
  if (n == nullptr) {
    if (!dflt) fail(&t, name, "missing");
    return dflt.value_or(0);
  }
  const std::optional<std::int64_t> v = n->is_integer() ? n->value<std::int64_t>() : std::nullopt;
  if (!v) {
    fail(n, name, "must be an integer");
    return dflt.value_or(0);
  }
  if (*v < min || *v > max) {
    fail(n, name, "out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]: " + std::to_string(*v));
    return dflt.value_or(0);
  }
  return *v;
}

bool TomlReader::boolean(const toml::table& t, const std::string& prefix, const std::string& key,
                         std::optional<bool> dflt) {
  const toml::node* n = t.get(key);
  const std::string name = join(prefix, key);
  if (n == nullptr) {
    if (!dflt) fail(&t, name, "missing");
    return dflt.value_or(false);
  }
  if (!n->is_boolean()) {
    fail(n, name, "must be true or false");
    return dflt.value_or(false);
  }
  return *n->value<bool>();
}

std::string TomlReader::string(const toml::table& t, const std::string& prefix, const std::string& key,
                               std::optional<std::string> dflt) {
  const toml::node* n = t.get(key);
  const std::string name = join(prefix, key);
  if (n == nullptr) {
    if (!dflt) fail(&t, name, "missing");
    return dflt.value_or(std::string());
  }
  if (!n->is_string()) {
    fail(n, name, "must be a string");
    return dflt.value_or(std::string());
  }
  return *n->value<std::string>();
}

std::vector<double> TomlReader::numbers(const toml::table& t, const std::string& prefix, const std::string& key,
                                        std::size_t count, std::optional<std::vector<double>> dflt, double min,
                                        double max) {
  const toml::node* n = t.get(key);
  const std::string name = join(prefix, key);
  std::vector<double> fallback = dflt.value_or(std::vector<double>(count, 0.0));
  if (n == nullptr) {
    if (!dflt) fail(&t, name, "missing");
    return fallback;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr || a->size() != count) {
    fail(n, name, "must be an array of " + std::to_string(count) + " numbers");
    return fallback;
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    const toml::node& e = *a->get(i);
    std::optional<double> v;
    if (e.is_floating_point() || e.is_integer()) v = e.value<double>();
    if (!v || !std::isfinite(*v)) {
      fail(&e, name + "[" + std::to_string(i) + "]", "must be a finite number");
      return fallback;
    }
    if (*v < min || *v > max) {
      fail(&e, name + "[" + std::to_string(i) + "]", "out of range [" + fmt(min) + ", " + fmt(max) + "]: " + fmt(*v));
      return fallback;
    }
    out.push_back(*v);
  }
  return out;
}

std::vector<std::string> TomlReader::strings(const toml::table& t, const std::string& prefix, const std::string& key,
                                             std::optional<std::vector<std::string>> dflt) {
  const toml::node* n = t.get(key);
  const std::string name = join(prefix, key);
  if (n == nullptr) {
    if (!dflt) fail(&t, name, "missing");
    return dflt.value_or(std::vector<std::string>{});
  }
  const toml::array* a = n->as_array();
  if (a == nullptr) {
    fail(n, name, "must be an array of strings");
    return {};
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (!e.is_string()) {
      fail(&e, name + "[" + std::to_string(i) + "]", "must be a string");
      return {};
    }
    out.push_back(*e.value<std::string>());
  }
  return out;
}

void TomlReader::only_keys(const toml::table& t, const std::string& prefix, const std::vector<std::string>& allowed) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    bool known = false;
    for (const auto& a : allowed) known = known || a == key;
    if (!known) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(&v, join(prefix, key), "unknown key (expected one of: " + list + ")");
    }
  }
}

std::string resolve_relative(const std::string& base_file, const std::string& ref) {
  const std::filesystem::path p(ref);
  if (p.is_absolute()) return ref;
  return (std::filesystem::path(base_file).parent_path() / p).lexically_normal().string();
}

}  // namespace rov::config
