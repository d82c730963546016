// Reading TOML files (toml++ from Debian, exceptions off) with errors that name the file,
// the line and the key: "FILE:LINE: KEY: what is wrong". Used for vehicle descriptions,
// scenarios and the firmware configuration; start-up code only, never in the loop.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace rov::config {

/// A parsed document plus the first error met while reading it.
class TomlReader {
 public:
  /// Parses `path`. On a syntax error, ok() is false and error() says where.
  explicit TomlReader(std::string path);
  ~TomlReader();
  TomlReader(const TomlReader&) = delete;
  TomlReader& operator=(const TomlReader&) = delete;

  [[nodiscard]] bool ok() const { return error_.empty(); }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const toml::table* root() const;

  /// Records an error at a node (or the file start), "FILE:LINE: KEY: message". Only the
  /// first error is kept.
  void fail(const toml::node* at, const std::string& key, const std::string& message);

  /// The sub-table `key` of `t` (nullptr when absent; an error when present but not a table).
  const toml::table* table(const toml::table& t, const std::string& prefix, const std::string& key, bool required);
  /// Every element of an array of tables (e.g. [[thruster]]).
  std::vector<const toml::table*> tables(const toml::table& t, const std::string& prefix, const std::string& key,
                                         bool required);

  /// Scalars and fixed arrays. `prefix` is the dotted table name for messages.
  /// Each returns the default (and records an error if required) when absent, and records
  /// an error when the type or range is wrong.
  double number(const toml::table& t, const std::string& prefix, const std::string& key, std::optional<double> dflt,
                double min, double max);
  std::int64_t integer(const toml::table& t, const std::string& prefix, const std::string& key,
                       std::optional<std::int64_t> dflt, std::int64_t min, std::int64_t max);
  bool boolean(const toml::table& t, const std::string& prefix, const std::string& key, std::optional<bool> dflt);
  std::string string(const toml::table& t, const std::string& prefix, const std::string& key,
                     std::optional<std::string> dflt);
  /// A numeric array of exactly n entries, each in [min, max].
  std::vector<double> numbers(const toml::table& t, const std::string& prefix, const std::string& key, std::size_t n,
                              std::optional<std::vector<double>> dflt, double min, double max);
  std::vector<std::string> strings(const toml::table& t, const std::string& prefix, const std::string& key,
                                   std::optional<std::vector<std::string>> dflt);

  /// Records an error for any key of `t` not in `allowed` (typos must not pass silently).
  void only_keys(const toml::table& t, const std::string& prefix, const std::vector<std::string>& allowed);

  /// Line of a key's value, or of the table when absent (0 when unknown).
  [[nodiscard]] std::uint32_t line_of(const toml::table& t, const std::string& key) const;

 private:
  struct Impl;
  std::string path_;
  std::string error_;
  Impl* impl_;
};

/// Resolves `ref` relative to the folder of `base_file` (absolute refs stay as they are).
std::string resolve_relative(const std::string& base_file, const std::string& ref);

}  // namespace rov::config
