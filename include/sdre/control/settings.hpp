#pragma once
/// @file
/// Settings by key, as a controller's reader sees them: a scenario file's [controllers.NAME]
/// table, or a Python dict. The reader asks for typed values; the table knows where each value
/// came from and puts that in its errors ("paper.toml:31:9: [controllers.sdre].care_method: ...").

#include <sdre/util/enum_names.hpp>
#include <sdre/util/option_table.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace sdre {

class SettingsTable {
 public:
  virtual ~SettingsTable() = default;
  virtual bool Has(std::string_view key) const = 0;
  /// A finite number (an integer is accepted). Each accessor throws, through Fail(), when the
  /// value has another type.
  virtual double Number(std::string_view key) const = 0;
  /// An integer in [min, max].
  virtual long long Integer(std::string_view key, long long min, long long max) const = 0;
  virtual bool Bool(std::string_view key) const = 0;
  virtual std::string String(std::string_view key) const = 0;
  /// An array of finite numbers.
  virtual std::vector<double> Numbers(std::string_view key) const = 0;
  /// An array of equally long arrays of numbers (a matrix, row by row).
  virtual std::vector<std::vector<double>> Rows(std::string_view key) const = 0;
  /// Throws the table's error (std::invalid_argument or a subclass) naming the key, with the
  /// location of its value when the table knows it.
  [[noreturn]] virtual void Fail(std::string_view key, const std::string& message) const = 0;
  /// The same, for entry `index` of an array value.
  [[noreturn]] virtual void FailAt(std::string_view key, std::size_t index, const std::string& message) const = 0;

  /// An enum value by its spelling (EnumNames); unknown spellings fail naming the known ones.
  template <typename E>
  E Enum(std::string_view key, const std::string& what) const {
    const std::string text = String(key);
    if (const auto v = EnumFromName<E>(text)) return *v;
    Fail(key, "unknown " + what + " \"" + text + "\"; known: " + EnumNameList<E>());
  }

  /// An options struct refused a value (its check's OptionError): fails at the error's key (at
  /// its entry `index` when it has one) when the table has that key, else at the table (a member
  /// no key of this table sets), with the error's sentence.
  [[noreturn]] void FailOption(const OptionError& error) const;
};

}  // namespace sdre
